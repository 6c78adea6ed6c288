"""ROS 2 glue of quad_rl: the policy_node (a ControllerNode around PolicyController)."""
