# Offboard libraries and the avs-server program.
