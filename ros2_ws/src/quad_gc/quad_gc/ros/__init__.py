"""ROS 2 glue of quad_gc: the gc_node (a ControllerNode around GeometricController)."""
