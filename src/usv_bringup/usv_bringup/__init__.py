"""
Graph files, launch files, the usv-cas CLI, the task node, bag record and replay.
"""
