# One broadcast of a vehicle's acoustic modem: sender, mode, own state, target estimate.
uint8 MODE_SEARCH=0
uint8 MODE_TRACK=1

std_msgs/Header header              # stamp: sim time t_k of the step it was produced; frame_id: map
uint16 sender                       # vehicle index N (/auvN)
uint8 mode                          # MODE_SEARCH or MODE_TRACK
int16 lead                          # the vehicle the sender takes for the lead (-1: none)
int16 slot                          # the sender's slot in the formation it steers to (0: lead)
geometry_msgs/Point slot_offset     # (along, cross, 0) m of that slot in the formation frame (cross to port)
geometry_msgs/Pose pose             # sender's position (X, Y, 0) and heading psi in map: orientation (0, 0, sin(psi/2), cos(psi/2))
geometry_msgs/Twist twist           # sender's body velocities: linear (u, v, 0), angular (0, 0, r)
TargetEstimate target               # the sender's best target estimate
