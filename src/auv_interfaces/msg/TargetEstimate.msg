# A target estimate as carried over the acoustic link (formation_planner's TargetEstimate).
# Each *_known flag says whether the field after it holds a value; without one the field is 0.
bool valid                          # false: no estimate; every other field is zero
builtin_interfaces/Time stamp       # sim time of the last contact that went into it
geometry_msgs/Point position        # (x, y, 0) m in map
bool heading_known
float64 heading                     # rad in map, counter-clockwise from +x (0 when not known)
bool speed_known
float64 speed                       # m/s over ground (0 when not known)
bool covariance_known
float64[16] covariance              # 4x4 over (x, y, vx, vy), row-major; zeros when not known
