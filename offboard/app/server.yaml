# avs-server defaults. Every key is optional; flags override them (avs-server --help).
listen_address: 127.0.0.1:50051    # non-loopback needs tls below
max_message_bytes: 16777216        # 16 MiB; larger messages fail with RESOURCE_EXHAUSTED
heartbeat_period_s: 0.1            # RobotLink heartbeat the server sends
heartbeat_timeout_s: 1.0           # robot silence after which its stream is closed
command_ack_timeout_s: 2.0         # SendCommand wait for an ack without a call deadline
shutdown_grace_s: 1.0              # in-flight calls get this long on SIGINT/SIGTERM
knowledge_dir: offboard/knowledge  # default knowledge (commonsense.yaml, learned.yaml), relative to the working directory
place_classifiers_dir: offboard/place_properties/models  # shape/size/appearance classifiers; "" for none
# maps_dir: maps                    # SaveMap writes here, known-map searches read here (created if missing); unset: no maps
# tls: {cert_file: server.crt, key_file: server.key}
# auth_token_file: token.txt       # SearchService then requires "authorization: Bearer <token>"
