"""
3-DOF maneuvering model of a podded-propulsion USV, steering gear, thrust, disturbances; RLS
identification; maneuver tests (Sun et al. 2018, Sect. III).
"""
