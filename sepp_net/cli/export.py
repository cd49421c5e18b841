"""``sepp-net export NETLIST -o MODEL.fmu``: an FMI 2.0 FMU (docs/fmu.md)."""
from __future__ import annotations

from ..outputs import Outputs
from .common import add_output, load_model


def cmd_export(args) -> None:
    from ..fmu import export_fmu
    with Outputs() as out:          # refuses an FMU path that is a file the netlist reads
        out.claim(args.output, "-o")
        model = load_model(args.netlist, out)
    path = export_fmu(model, args.output)
    counts = model.dae.counts
    print(f"wrote {path}: FMI 2.0 Model Exchange and Co-Simulation, "
          f"{counts['states']} states, {len(model.dae.aliases)} outputs, "
          f"{len(model.netlist.inputs)} inputs")


def register(sub) -> None:
    p = sub.add_parser("export", help="export a netlist as an FMI 2.0 FMU",
                       description="Write an FMI 2.0 FMU (Model Exchange and Co-Simulation) "
                       "compiled from the model's CasADi C code (needs a C compiler).")
    p.add_argument("netlist")
    add_output(p, "MODEL.fmu", "the FMU file to write", required=True)
    p.set_defaults(func=cmd_export)
