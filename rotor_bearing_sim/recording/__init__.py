"""MCAP recording in the layout rosbag2 (Jazzy) writes: schemas, channels, QoS metadata."""
