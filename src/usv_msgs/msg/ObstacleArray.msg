# Static obstacles known to the vessel (published transient-local).

std_msgs/Header header      # frame_id: map
Obstacle[] obstacles
