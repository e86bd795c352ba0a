"""Estimates the supervisor reads from the robot itself (thesis sec. 4.3 assumptions): the risk
of fall r_fall."""
