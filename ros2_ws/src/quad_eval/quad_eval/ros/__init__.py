"""ROS 2 glue of quad_eval: the recorder node (every interface topic into a rosbag2 bag)."""
