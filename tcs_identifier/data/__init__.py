"""Data files: CSV and rosbag2 readers and writers, signal-name mapping."""
