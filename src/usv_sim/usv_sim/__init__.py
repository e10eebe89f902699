"""
Simulator: world, scenarios, vessels, in-process closed loop, metrics and reports; the sim node
publishing /clock.
"""
