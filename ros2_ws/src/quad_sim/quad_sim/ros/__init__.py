"""ROS 2 glue of quad_sim: QoS, parameters, spinning, message conversion, the nodes and the
controller-node base. Everything outside this folder is pure (never imports rclpy)."""
