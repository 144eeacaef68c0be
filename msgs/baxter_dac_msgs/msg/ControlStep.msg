# One control period of the baxter_dac controller: the reference it tracked, the error, the command, the
# DAC's signals (eq. 5 and 22 of the paper), the law's compute time and the supervisor's state, in one
# message (topic /baxter_dac/control_step, every `diagnostics.decimation`-th stepped period).
# Per-joint arrays are in the order of `name`.

uint8 IDLE = 0
uint8 ACTIVE = 1
uint8 HOLD = 2
uint8 RECOVERING = 3

# stamp: the stamp of the joint state this period answered (pairs it with the state and the command)
std_msgs/Header header
# [s] the trajectory's start on the same clock: t = stamp - trajectory_start
float64 trajectory_start
string[] name

# reference q_r [rad], its velocity [rad/s] and acceleration [rad/s^2] (blended while RECOVERING)
float64[] position_ref
float64[] velocity_ref
float64[] acceleration_ref
# tracking error e = q_r - q [rad] and its rate [rad/s]
float64[] position_error
float64[] velocity_error
# the command sent this period: [N.m] in torque mode, [rad] in a position hold (mode says which)
float64[] command
# baxter_core_msgs/JointCommand mode of that command (1 position, 3 torque)
uint8 mode

# the DAC's signals: f (eq. 22), the adaptive gains k1, k2 and their states z1, z2 (eq. 5); empty for a
# controller without them
float64[] f
float64[] k1
float64[] k2
float64[] z1
float64[] z2

# [us] wall time of the law's step
float64 step_time_us
# the supervisor's state after this period (IDLE, ACTIVE, HOLD, RECOVERING)
uint8 supervisor
# stepped periods since the controller started (a gap in it is a decimation or a lost message)
uint64 period
