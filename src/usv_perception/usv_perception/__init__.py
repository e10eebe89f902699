"""
Perception layer: target tracker (reports to tracks), AIS NMEA input (pyais), geodesy.
"""
