"""shoal.view, the command shoal-view (`python -m shoal.view`): watch a shoal run in Rerun's web
viewer, live from the bus or from a recorded log.

Modules: cli (the command), scene (what a run's SHOAL_RUN_INFO says about the tank and the
robots), bridge (LCM messages to Rerun entities), layout (the fixed default layout), logread
(reading a recorded log), server (Rerun's own server, bound to 127.0.0.1), live (joining a bus).
"""
