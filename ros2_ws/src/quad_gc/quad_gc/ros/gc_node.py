"""gc_node: the geometric controller (quad_gc.controller.GeometricController) at 50 Hz behind the
shared controller glue (quad_sim.ros.controller_node): subscribes odom + reference, publishes
cmd_wrench. Parameters: `gains` (a shipped gain-set NAME or a YAML file), `mode` (reference
information 'ff' | 'none' | 'pid'; empty = the gain set's own) and the common ones (vehicle,
clock_mode, trigger, input, dtype, horizon)."""

from quad_sim.ros.controller_node import ControllerNode
from quad_sim.ros.params import Param, one_of
from quad_sim.ros.spin import run_node

DEFAULT_GAINS = "GC-Opt-Liss-FF"


class GcNode(ControllerNode):
    extra_params = [
        Param(
            "gains",
            DEFAULT_GAINS,
            "gain set: shipped NAME or YAML file",
            lambda v: None if v else "must name a gain set or a YAML file",
            read_only=True,
        ),
        Param(
            "mode",
            "",
            "reference information: '' (the gain set's), ff, none, pid",
            one_of("", "ff", "none", "pid"),
            read_only=True,
        ),
    ]

    def __init__(self, **kwargs):
        super().__init__("gc_node", **kwargs)

    def make_controller(self, values, vehicle, dtype):
        from quad_gc.controller import GeometricController
        from quad_gc.gains import load_gains

        gains = load_gains(values["gains"], vehicle.name)
        controller = GeometricController(
            gains, vehicle, mode=values["mode"] or None, dtype=dtype, horizon=self.horizon
        )
        return controller, {
            "kind": "gc",
            "source": values["gains"],
            "name": gains.name,
            "mode": controller.mode,
        }


def main(args=None):
    raise SystemExit(run_node(GcNode, "gc_node", args))


if __name__ == "__main__":
    main()
