"""ROS 2 glue of quad_eval: the recorder node (every interface topic into a rosbag2 bag) and the
benchmark's ROS side, node hosting (hosting) and its client of the graph (orchestrator).
Everything outside this folder is pure (never imports rclpy)."""
