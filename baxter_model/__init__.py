"""baxter_model: the bottom layer under both packages.

Errors, the right arm's joint table, parameter declarations (:class:`~baxter_model.paramspec.ParamSpec`),
URDF reading, the Pinocchio and MuJoCo models, and the ROS glue every node shares (topics, QoS,
parameter declaration, the node runner). It imports nothing of ``baxter_dac`` or ``baxter_sim``.
"""
