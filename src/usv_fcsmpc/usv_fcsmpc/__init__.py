"""
Finite-control-set MPC collision avoidance (Sun et al. 2018, Sect. V); the fcsmpc node and timing
benchmark.
"""
