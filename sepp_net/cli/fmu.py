"""Subcommand ``sepp-net export NETLIST --fmu model.fmu`` (docs/fmu.md)."""
from __future__ import annotations


def cmd_export(args) -> None:
    from ..fmu import export_fmu
    from ..outputs import Outputs
    from .main import load_model
    with Outputs() as out:          # refuses an FMU path that is a file the netlist reads
        out.claim(args.fmu, "-o")
        model = load_model(args.netlist, out)
    path = export_fmu(model, args.fmu)
    counts = model.dae.counts
    print(f"wrote {path}: FMI 2.0 Model Exchange and Co-Simulation, "
          f"{counts['states']} states, {len(model.dae.aliases)} outputs, "
          f"{len(model.netlist.inputs)} inputs")


def register(sub) -> None:
    """Add ``export`` to the ``sepp-net`` parser."""
    p = sub.add_parser("export", help="export a netlist as an FMI 2.0 FMU",
                       description="Write an FMI 2.0 FMU (Model Exchange and Co-Simulation) "
                       "compiled from the model's CasADi C code (needs a C compiler).")
    p.add_argument("netlist")
    p.add_argument("-o", "--output", "--fmu", dest="fmu", required=True, metavar="MODEL.fmu",
                   help="the FMU file to write (-o/--output as in every command; --fmu)")
    p.set_defaults(func=cmd_export)
