# Reports (on ais/reports, as they arrive) or tracks (on targets, dead-reckoned to header.stamp).

std_msgs/Header header      # stamp: control instant for tracks, publication time for reports
TargetTrack[] tracks
