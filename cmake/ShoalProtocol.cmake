# The bus protocol's constants, once: channel names, the simulator's bus, the robot buses' port
# offsets and the announcement period. configure_file() writes them into the C++ header
# shoal/protocol.h (src/common/shoal/protocol.h.in) and the Python module shoal.protocol
# (src/python/shoal/protocol.py.in), so the C++ processes, shoal.node and the viewer cannot
# disagree.
set(SHOAL_CH_TRUTH "SHOAL_TRUTH")
set(SHOAL_CH_TICK "SHOAL_TICK")
set(SHOAL_CH_HELLO "SHOAL_HELLO")
set(SHOAL_CH_RUN_INFO "SHOAL_RUN_INFO")
set(SHOAL_CH_RUN_SUMMARY "SHOAL_RUN_SUMMARY")
# Per-robot channels: SHOAL_R<id>_<KIND>.
set(SHOAL_CH_ROBOT_PREFIX "SHOAL_R")
set(SHOAL_KIND_CAM_LEFT "CAM_LEFT")
set(SHOAL_KIND_CAM_RIGHT "CAM_RIGHT")
set(SHOAL_KIND_CAMS_SHM "CAMS_SHM")
set(SHOAL_KIND_LED_RAYS "LED_RAYS")
set(SHOAL_KIND_DEPTH "DEPTH")
set(SHOAL_KIND_LEADER "LEADER")
set(SHOAL_KIND_BLOBS "BLOBS")
set(SHOAL_KIND_FINS "FINS")
# A port the robots (LCM's default 7667) never use, ttl=0 so that nothing leaves the host, and a
# receive buffer large enough for bursts of camera images.
set(SHOAL_SIM_BUS_URL "udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608")
set(SHOAL_LCM_DEFAULT_PORT 7667)
set(SHOAL_ROBOT_PORT_OFFSET 100)
set(SHOAL_CAMERA_PORT_OFFSET 200)
set(SHOAL_HELLO_PERIOD_S 0.5)
