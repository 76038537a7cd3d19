"""Configuration: scenarios and their typed sections, actuator profiles, study ranges; the checks and messages.

The bottom layer of the runtime: it imports nothing else of cableswing.
"""
