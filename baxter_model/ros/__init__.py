"""ROS glue shared by every node of both packages: topic names and QoS, parameter declaration, node runner."""
