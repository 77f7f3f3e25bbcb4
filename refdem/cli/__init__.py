"""The ``refdem`` command line: :func:`main`, the console script, and :func:`build_parser`.

``shapes`` and ``run`` are defined here; ``verify`` and ``accuracy`` (:mod:`refdem.cli.verify`),
``figures`` and ``sweep`` (:mod:`refdem.cli.figures`) and ``conformance``
(:mod:`refdem.cli.conformance`) register themselves. The description, the version and the
examples at the end of every help text come from :mod:`refdem.cli.front_door`.

Errors in the input (a bad scene, a bad argument) end with a one-line message and exit code 2;
an interrupted run ends with exit code 130 after writing a checkpoint. ``refdem`` without a
command prints the help and exits with 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from refdem.biaxial.cell import cell_from_table
from refdem.cli.biaxial import CELL_OPTIONS, add_biaxial_arguments, run_biaxial
from refdem.cli.front_door import DESCRIPTION, epilog, overview, refdem_version
from refdem.cli.options import positive_integer, positive_number, refuse_given
from refdem.scene import Scene, SceneError, read_toml
from refdem.simulation import DEFAULT_ENGINE, ENGINES

NOT_FOR_BIAXIAL = ("steps", "until")
"""Options of ``refdem run`` that a biaxial cell refuses: its run length is set by the protocol
(preparation until the packing settles, compression to ``--max-strain``)."""


def _command_shapes(arguments) -> int:
    from refdem.paper_figures.shape_figures import write_shape_figures

    for path in write_shape_figures(Path(arguments.out)):
        print(path)
    return 0


def _command_run(arguments) -> int:
    from refdem.runner import RunInterrupted, run_with_output
    from refdem.simulation import Simulation, SimulationError

    biaxial_refusal = ("not used by a biaxial run (it prepares until the packing settles, then compresses "
                       "to --max-strain)")
    if arguments.scene == "biaxial":
        refuse_given(arguments, NOT_FOR_BIAXIAL, biaxial_refusal)
        return run_biaxial(arguments)
    data = read_toml(arguments.scene)
    if "biaxial_cell" in data:
        extra = sorted(set(data) - {"biaxial_cell"})
        if extra:
            raise SceneError(f"{arguments.scene}: unknown key {extra[0]!r}; a biaxial cell file holds only the "
                             "table [biaxial_cell]")
        refuse_given(arguments, NOT_FOR_BIAXIAL, biaxial_refusal)
        refuse_given(arguments, ("paper",), f"not used with {arguments.scene}, which gives the cell to start from")
        return run_biaxial(arguments, cell_from_table(data["biaxial_cell"]))
    refuse_given(arguments, CELL_OPTIONS, "used only with 'biaxial' or a [biaxial_cell] file")
    scene = Scene.from_dict(data)
    try:
        simulation = Simulation(scene, engine=arguments.engine or DEFAULT_ENGINE)
    except SimulationError as error:  # the scene's own start (bodies set up overlapping), before any output
        raise SceneError(f"{arguments.scene}: its initial state is refused: {error}") from None
    steps = arguments.steps or scene.output.steps
    duration = arguments.until or scene.output.duration
    if not steps and duration:
        steps = int(round(duration / simulation.dt))
    if not steps:
        raise SceneError("give the run length: --steps N or --until SECONDS, or output.steps / output.duration")
    out_dir = Path(arguments.out)
    on_output = None
    if arguments.vtk_every:
        from refdem.paraview import ParaviewSeries

        on_output = ParaviewSeries(out_dir / "paraview", arguments.vtk_every, scene.output.every)
    print(f"[refdem] {arguments.scene}: {len(scene.bodies)} bodies, dt = {simulation.dt:.4g} s "
          f"(T/{simulation.model.contact_time / simulation.dt:.3g}), {steps} steps -> {out_dir}", file=sys.stderr)
    try:
        result = run_with_output(simulation, out_dir, steps, resume=arguments.resume, progress=not arguments.quiet,
                                 on_output=on_output)
    except RunInterrupted as interrupted:
        print(f"[refdem] {interrupted}", file=sys.stderr)
        return 130
    except SimulationError as error:
        print(f"[refdem] stopped: {error}; last good state in {out_dir / 'diagnostic.npz'}", file=sys.stderr)
        return 3
    print(f"[refdem] {result.steps} steps in {result.seconds:.1f} s; wrote {out_dir / 'timeseries.csv'}",
          file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The parser of the ``refdem`` command line with every subcommand.

    Returns
    -------
    argparse.ArgumentParser
        Its subcommands set ``handler``, the function that runs the parsed command.
    """
    parser = argparse.ArgumentParser(prog="refdem", description=DESCRIPTION, epilog=overview(),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"refdem {refdem_version()}")
    commands = parser.add_subparsers(dest="command", required=True)

    shapes = commands.add_parser("shapes", help="draw the paper's Fig. 1, 3, 4, 6 equivalents",
                                 epilog=epilog("shapes"), formatter_class=argparse.RawDescriptionHelpFormatter)
    shapes.add_argument("--out", required=True, help="folder for the PNG files")
    shapes.set_defaults(handler=_command_shapes)

    run = commands.add_parser("run", help="run a TOML scene, or 'biaxial' for the paper's test",
                              epilog=epilog("run"), formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("scene", help="a scene file (TOML) or 'biaxial'")
    run.add_argument("--out", default=None, help="output folder (default: run-<scene name>)")
    run.add_argument("--engine", choices=ENGINES, default=None,
                     help="default: compiled for 'biaxial' and cell files (vectorized without numba), "
                          f"{DEFAULT_ENGINE} for scene files")
    run.add_argument("--resume", action="store_true",
                     help="continue from the checkpoint in --out (a biaxial run always does)")
    run.add_argument("--steps", type=positive_integer, help="number of steps (total; scene files only)")
    run.add_argument("--until", type=positive_number, help="simulated time [s] (scene files only)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--vtk-every", type=positive_integer, default=0, metavar="N",
                     help="write a ParaView frame every N steps into OUT/paraview (a multiple of the output "
                          "interval; docs/paraview.md)")
    add_biaxial_arguments(run)
    run.set_defaults(handler=_command_run)
    _add_other_commands(commands)
    return parser


def _add_other_commands(commands) -> None:
    """verify / accuracy / figures / sweep / rerun / conformance register themselves from their
    own modules."""
    from refdem.cli import conformance, figures, rerun, verify

    verify.register(commands)
    figures.register(commands)
    rerun.register(commands)
    conformance.register(commands)


def main(argv: list[str] | None = None) -> int:
    """Run the ``refdem`` command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``refdem``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0 done, 1 a check failed, 2 a bad input (and no arguments at all, after
        printing the help to stderr), 3 a run stopped on a simulation error, 130 interrupted.
        Errors that argparse finds raise SystemExit(2) after naming the option.
    """
    parser = build_parser()
    if not (sys.argv[1:] if argv is None else argv):
        parser.print_help(sys.stderr)
        return 2
    arguments = parser.parse_args(argv)
    if arguments.command == "run" and arguments.out is None:
        arguments.out = f"run-{Path(arguments.scene).stem}"
    try:
        return arguments.handler(arguments)
    except (SceneError, ValueError) as error:
        print(f"refdem: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
