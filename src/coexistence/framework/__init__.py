"""The complete framework in the loop (thesis sec. 4.5, Fig. 4.5).

perception -> safety supervisor -> behaviors -> task generators -> robot. The loop does not
know whether the robot is the reduced model or the full body.
"""
