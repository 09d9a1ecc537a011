"""Builds build/fmu/QuadrotorSystem.fmu: one FMI 2.0 co-simulation FMU holding the controller and
the plant and their connections, for tools that import a single FMU only.

Built with fmu-manipulation-toolbox's FMU Container (``fmu_manipulation_toolbox.assembly``), in
its *sequential* mode: each container step runs the embedded FMUs one after the other in the
order they are declared, the controller first, and hands each FMU's outputs to the next one
within the step. That is our own master's Gauss-Seidel order (plant outputs y(t_k) ->
controller doStep -> u_k -> plant doStep), so the container flies exactly like
scripts/quadsim/master.py at the same step.

Why this tool and not fmpy's ``fmpy.container_fmu`` (FMPy 0.3.32): the toolbox's container
passes ``fmpy.validation.validate_fmu`` out of the box; fmpy's does not (its
``create_container_fmu`` writes no ModelStructure, so "ModelStructure/Outputs must have exactly
one entry for each variable with causality='output'"), and even with a ModelStructure supplied
its container cannot be instantiated with FMI 2.0 components: ``write_configuration`` writes the
connections' FMI 2.0 type name ("Real") where the container binary expects "Float64" ("Failed
to parse configuration file: unknown variant `Real`"), and it has no Enumeration type for exposed
parameters. It also steps all components before it exchanges (Jacobi).

The toolbox warns at build time "Loop of links through the embedded FMU 'controller.fmu': it is
initialized without the values its inputs get from the loop": the controller is initialized with
its inputs at their start values (0), before the plant's first outputs reach it, as in our master
(which sets the controller's inputs only before its first doStep); the first container step then
hands the plant's initial outputs to the controller before the controller steps, so nothing is
lost (tests/python/test_interop.py flies a start off the origin too: identical to our master).

The container's GUID is a fresh uuid4 on every build, so the archive differs from build to build.

The container's interface (names as the container exposes them):
- parameters: every parameter of both FMUs, prefixed with the instance name, e.g.
  ``controller.trajectory`` (3 = case2), ``plant.payload_model`` (3 = paper_case2),
  ``plant.disturbance_onset``; the Enumeration parameters become Integer parameters (the
  toolbox exposes them so), with the same item values;
- inputs: the inputs nobody inside drives: the controller's reference inputs ``x_ref`` ..
  ``psi_ref`` and the plant's ``d_ext_x`` .. ``d_ext_z``;
- outputs: the control ``u1`` .. ``u4``, the plant's measured outputs ``x`` .. ``psi_dot``
  and every other output of both FMUs under its own name (``x_true``, ``z_d``, ...).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from fmpy import read_model_description
from fmu_manipulation_toolbox.assembly import Assembly, AssemblyNode

CONTROLLER = "QuadrotorController.fmu"
PLANT = "QuadrotorPlant.fmu"
SYSTEM = "QuadrotorSystem.fmu"
STEP = 1e-3  # the container's fixed internal step: the controller's sample period


def connections(controller_fmu: Path, plant_fmu: Path) -> tuple[list[str], list[str]]:
    """Connections by equal names, as in scripts/quadsim/master.py: (plant outputs feeding
    controller inputs, controller outputs feeding plant inputs)."""
    c = {v.name: v.causality for v in read_model_description(str(controller_fmu)).modelVariables}
    p = {v.name: v.causality for v in read_model_description(str(plant_fmu)).modelVariables}
    to_controller = [n for n, k in p.items() if k == "output" and c.get(n) == "input"]
    to_plant = [n for n, k in c.items() if k == "output" and p.get(n) == "input"]
    return to_controller, to_plant


def build(fmu_dir: Path, name: str = SYSTEM) -> Path:
    fmu_dir = fmu_dir.resolve()
    to_controller, to_plant = connections(fmu_dir / CONTROLLER, fmu_dir / PLANT)
    if not to_controller or not to_plant:
        raise SystemExit("build-container: the FMUs share no variable names; nothing to connect")
    node = AssemblyNode(
        name,
        step_size=STEP,
        sequential=True,  # Gauss-Seidel in declaration order: controller, then plant
        auto_link=False,  # the links are made explicitly below, by the master's rule
        auto_input=True,
        auto_output=True,
        auto_parameter=True,
    )
    # The names before the paths are the instance names: they prefix the exposed parameters.
    node.add_fmu("controller.fmu", CONTROLLER)
    node.add_fmu("plant.fmu", PLANT)
    for v in to_controller:
        node.add_link("plant.fmu", v, "controller.fmu", v)
        node.add_output("plant.fmu", v, v)
    for v in to_plant:
        node.add_link("controller.fmu", v, "plant.fmu", v)
        node.add_output("controller.fmu", v, v)
    assembly = Assembly(fmu_directory=fmu_dir)
    assembly.root = node
    assembly.make_fmu()
    return fmu_dir / name


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path("build/fmu"))
    args = parser.parse_args(argv)
    # The toolbox logs every exposed port at INFO; keep its warnings and errors.
    logging.basicConfig(level=logging.WARNING, format="build-container: %(levelname)s %(message)s")
    for fmu in (CONTROLLER, PLANT):
        if not (args.fmu_dir / fmu).exists():
            print(f"build-container: {args.fmu_dir / fmu} is missing: run scripts/build-fmus", file=sys.stderr)
            return 1
    path = build(args.fmu_dir)
    print(f"build-container: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
