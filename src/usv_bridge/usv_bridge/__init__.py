"""
Execution layer for a real boat: MAVLink bridge node (pymavlink).
"""
