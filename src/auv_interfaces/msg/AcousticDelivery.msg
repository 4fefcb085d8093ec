# What one receiver hears in one step from the acoustic channel (possibly nothing).
std_msgs/Header header              # stamp: the step t_k at which the packets are heard
uint16 receiver                     # vehicle index of the receiver
AcousticPacket[] packets            # packets delivered this step (each keeps its own stamp)
