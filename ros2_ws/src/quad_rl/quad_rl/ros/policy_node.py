"""policy_node: a trained RL policy (quad_rl.controller.PolicyController) at 50 Hz behind the
shared controller glue (quad_sim.ros.controller_node): subscribes odom + reference, publishes
cmd_wrench. Parameters: `policy` (a shipped policy NAME or a .pt file), optional expectations
`mode` ('ff' | 'none') and `point` ('ee' | 'com') that a mismatched policy fails at start-up,
and the common ones (vehicle, clock_mode, trigger, input, dtype, horizon)."""

from quad_sim.ros.controller_node import ControllerNode
from quad_sim.ros.params import Param, one_of
from quad_sim.ros.spin import run_node

DEFAULT_POLICY = "RL-Opt-Liss-FF"


class PolicyNode(ControllerNode):
    extra_params = [
        Param(
            "policy",
            DEFAULT_POLICY,
            "policy: shipped NAME or .pt file",
            lambda v: None if v else "must name a policy or a .pt file",
            read_only=True,
        ),
        Param(
            "mode",
            "",
            "expected reference mode: '' (any), ff, none",
            one_of("", "ff", "none"),
            read_only=True,
        ),
        Param(
            "point",
            "",
            "expected observed point: '' (any), ee, com",
            one_of("", "ee", "com"),
            read_only=True,
        ),
    ]

    def __init__(self, **kwargs):
        super().__init__("policy_node", **kwargs)

    def make_controller(self, values, vehicle, dtype):
        from quad_rl.controller import PolicyController

        controller = PolicyController(
            values["policy"],  # a shipped NAME is looked up for this vehicle
            vehicle,
            dtype=dtype,
            mode=values["mode"] or None,
            point=values["point"] or None,
        )
        return controller, {
            "kind": "rl",
            "source": values["policy"],
            "name": controller.policy.name,
        }


def main(args=None):
    raise SystemExit(run_node(PolicyNode, "policy_node", args))


if __name__ == "__main__":
    main()
