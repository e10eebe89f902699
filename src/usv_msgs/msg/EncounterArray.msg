# Encounters of the own ship with every tracked target at header.stamp.

std_msgs/Header header
Encounter[] encounters
