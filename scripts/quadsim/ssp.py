"""The coupled system as an SSP 1.0 package, and flying it with fmpy's SSP support.

``build/fmu/QuadrotorSystem.ssp`` (written by :func:`write_ssp`, a deterministic zip: sorted
entries, fixed timestamps and permissions, so the same FMUs and scenarios give the same bytes):

    SystemStructure.ssd        the system: both FMUs as components, the connections by equal
                               names, and a ParameterBinding to resources/case1.ssv (the default)
    case2.ssd, case3.ssd, ...  the same system bound to the other scenarios' parameter sets
                               (SSP 1.0 allows further .ssd files at the archive root as
                               variants of the system; SystemStructure.ssd is the default one)
    resources/QuadrotorController.fmu, resources/QuadrotorPlant.fmu
    resources/<scenario>.ssv   one parameter set per scenario (controller.* and plant.* names,
                               hierarchical as SSP 1.0 defines them for a system-level binding)

Each component declares connectors for the connected inputs and outputs, for the outputs we
record, and one of kind ``parameter`` for every FMU parameter that a parameter set of the package
binds (:func:`bound_parameters`; typed as the FMU variable: Real with its unit, Integer, Boolean,
or Enumeration naming a type of the SSD's ``Enumerations``).

What ``fmpy.ssp.simulate_ssp`` (fmpy 0.3.32, ``fmpy/ssp/simulation.py``) does with it -- read
from its source and measured (tests/python/test_scenarios.py):

* It reads ``SystemStructure.ssd`` only (variants are ignored), and it *parses* the
  ParameterBindings (``read_ssd`` loads the .ssv) but **never applies them**: without its
  ``parameter_set=`` argument the FMUs fly on their own start values (the controller's case1
  reference, a plant with no wind and no payload: d = 0 throughout). ``parameter_set`` must be a
  ``fmpy.ssp.ssd.ParameterSet`` whose names are ``<component>.<variable>``: a name such as
  ``parameter_set="case2"`` raises ``AttributeError: 'str' object has no attribute
  'parameters'`` in fmpy's ``set_parameters``.
* Its ``set_value`` converts with ``int(value)`` for enumerations and ``value != 0.0`` for
  Booleans, so the package's own .ssv read with ``fmpy.ssp.ssd.read_ssv`` (values as strings in
  the standard spelling: an enumeration item *name*, ``"true"``/``"false"``) raises
  ``ValueError: invalid literal for int() with base 10: 'case2'``, and would set every Boolean
  true. :func:`fmpy_parameter_set` converts them (item name -> its integer, Boolean -> 1.0/0.0):
  ``simulate_ssp(path, parameter_set=fmpy_parameter_set(path, "case2"))`` flies Case 2.
* It records every connector declared in the SSD: the outputs, the inputs (copies of the outputs
  connected to them) and the parameter connectors, which it neither sets nor reads (always 0.0
  in its result: read the parameters from the .ssv, not from there).
* Its master is **Jacobi**: each macro step it steps every component on the connector values of
  the previous step, then copies all connections. The controller still sees y(t_k) at its
  sample t_k (the plant outputs after the previous step), but the plant integrates
  [t_k, t_k + h) with the controller output of the *previous* sample u_{k-1}: one extra
  communication step (1 ms) of delay in the actuation path compared with our Gauss-Seidel master
  (:mod:`quadsim.master`), plus a first step with zero inputs on both sides (u = 0 instead of
  the hover trim for 1 ms; the controller's first sample sees y = 0 instead of the initial
  outputs). Each recorded row holds the values *after* its step, labelled with the step's start
  time, and there is no row for t = 0: :func:`fly_ssp` realigns them (plant outputs to t_{k+1},
  controller outputs to t_k) and adds the t = 0 row, so its result equals
  ``quadsim.master`` with ``coupling="fmpy-jacobi"`` bit for bit.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import time
import zipfile
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
from fmpy import read_model_description

from . import master
from .master import FmuError, Result

SSP_NAME = "QuadrotorSystem.ssp"
COMPONENTS = (("controller", "QuadrotorController.fmu"), ("plant", "QuadrotorPlant.fmu"))
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)

NS = (
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
    'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
)


def _fmt_real(v: float) -> str:
    return repr(float(v))


def _a(v) -> str:
    return quoteattr(str(v))


class Models:
    """The two model descriptions, by component name."""

    def __init__(self, controller_fmu: str, plant_fmu: str) -> None:
        self.paths = {"controller": controller_fmu, "plant": plant_fmu}
        self.md = {name: read_model_description(path) for name, path in self.paths.items()}
        self.vars = {name: {v.name: v for v in md.modelVariables} for name, md in self.md.items()}

    def names(self, comp: str, causality: str) -> list[str]:
        return [v.name for v in self.md[comp].modelVariables if v.causality == causality]

    def variable(self, comp: str, name: str) -> Any:
        try:
            return self.vars[comp][name]
        except KeyError:
            raise KeyError(f"{self.md[comp].modelName} has no variable named {name!r}") from None

    def units(self) -> dict[str, dict[str, Any]]:
        """name -> BaseUnit attributes, from both FMUs' UnitDefinitions."""
        out = {}
        for md in self.md.values():
            for u in md.unitDefinitions:
                b = u.baseUnit
                attrs: dict[str, Any] = {}
                if b is not None:
                    for key in ("kg", "m", "s", "A", "K", "mol", "cd", "rad"):
                        val = getattr(b, key, 0)
                        if val:
                            attrs[key] = int(val)
                    if getattr(b, "factor", 1.0) not in (1, 1.0, None):
                        attrs["factor"] = float(b.factor)
                    if getattr(b, "offset", 0.0) not in (0, 0.0, None):
                        attrs["offset"] = float(b.offset)
                out[u.name] = attrs
        return out


def connections(models: Models) -> list[tuple[str, str, str, str]]:
    """(start element, start connector, end element, end connector), by equal names, in the
    order of the master (plant outputs -> controller inputs, controller outputs -> plant)."""
    p_out, c_out = set(models.names("plant", "output")), set(models.names("controller", "output"))
    to_c = [n for n in models.names("controller", "input") if n in p_out]
    to_p = [n for n in models.names("plant", "input") if n in c_out]
    return [("plant", n, "controller", n) for n in to_c] + [("controller", n, "plant", n) for n in to_p]


def _connector_xml(models, comp, name, kind) -> str:
    v = models.variable(comp, name)
    if v.type == "Real":
        unit = f" unit={_a(v.unit)}" if v.unit else ""
        t = f"<ssc:Real{unit}/>"
    elif v.type == "Integer":
        t = "<ssc:Integer/>"
    elif v.type == "Boolean":
        t = "<ssc:Boolean/>"
    elif v.type == "Enumeration":
        t = f"<ssc:Enumeration name={_a(v.declaredType.name)}/>"  # declared in the SSD's Enumerations
    else:
        raise TypeError(f"{comp}.{name}: connectors of type {v.type} are not written")
    return f'        <ssd:Connector name={_a(name)} kind="{kind}">{t}</ssd:Connector>'


def bound_parameters(scenarios: list) -> dict[str, list[str]]:
    """component -> the names of its parameters that some parameter set of the package binds
    (every scenario's, in order of first appearance): each gets a connector of kind
    ``parameter`` (SSP 1.0: for an FMU variable of causality parameter)."""
    out: dict[str, list[str]] = {comp: [] for comp, _ in COMPONENTS}
    for sc in scenarios:
        for comp, name, _ in scenario_parameters(sc):
            if name not in out[comp]:
                out[comp].append(name)
    return out


def ssd_xml(models: Models, record: dict, scenario: str, stop_time: float, parameters: dict | None = None) -> str:
    """SystemStructure.ssd text, bound to resources/<scenario>.ssv; ``parameters``: component ->
    the parameters that get a connector of kind parameter (:func:`bound_parameters`)."""
    conns = connections(models)
    used_units = set()
    used_enums: dict[str, Any] = {}
    comp_xml = []
    for comp, fmu in COMPONENTS:
        ins = [e for (_, _, ee, e) in conns if ee == comp]
        outs = [s for (se, s, _, _) in conns if se == comp]
        outs += [n for n in record.get(comp, []) if n not in outs]
        pars = list((parameters or {}).get(comp, []))
        lines = [_connector_xml(models, comp, n, "input") for n in ins]
        lines += [_connector_xml(models, comp, n, "output") for n in outs]
        lines += [_connector_xml(models, comp, n, "parameter") for n in pars]
        for n in ins + outs + pars:
            v = models.variable(comp, n)
            if v.type == "Real" and v.unit:
                used_units.add(v.unit)
            if v.type == "Enumeration":
                used_enums[v.declaredType.name] = v.declaredType
        comp_xml.append(
            f'      <ssd:Component name="{comp}" type="application/x-fmu-sharedlibrary" '
            f'source="resources/{fmu}">\n'
            "        <ssd:Connectors>\n" + "\n".join("  " + line for line in lines) + "\n"
            "        </ssd:Connectors>\n"
            "      </ssd:Component>"
        )
    conn_xml = [
        f'      <ssd:Connection startElement="{se}" startConnector={_a(s)} endElement="{ee}" endConnector={_a(e)}/>'
        for se, s, ee, e in conns
    ]
    units = models.units()
    unit_xml = []
    for u in sorted(used_units):
        attrs = " ".join(f"{k}={_a(v)}" for k, v in units.get(u, {}).items())
        unit_xml.append(f"    <ssc:Unit name={_a(u)}><ssc:BaseUnit {attrs}/></ssc:Unit>")
    enum_xml = ""
    if used_enums:
        parts = []
        for ename in sorted(used_enums):
            items = sorted(used_enums[ename].items, key=lambda i: int(i.value))
            item_xml = "".join(f"<ssc:Item name={_a(i.name)} value={_a(int(i.value))}/>" for i in items)
            parts.append(f"    <ssc:Enumeration name={_a(ename)}>{item_xml}</ssc:Enumeration>")
        enum_xml = "  <ssd:Enumerations>\n" + "\n".join(parts) + "\n  </ssd:Enumerations>\n"
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<ssd:SystemStructureDescription {NS} version="1.0" name="QuadrotorSystem" '
        'generationTool="scripts/quadsim/ssp.py">\n'
        f'  <ssd:System name="QuadrotorSystem" description="Quadrotor plant and position '
        f"controller (ESO + adaptive RBF and four baselines), closed by equal names; "
        f'parameters of scenario {scenario}.">\n'
        "    <ssd:ParameterBindings>\n"
        f'      <ssd:ParameterBinding type="application/x-ssp-parameter-set" '
        f'source="resources/{scenario}.ssv"/>\n'
        "    </ssd:ParameterBindings>\n"
        "    <ssd:Elements>\n" + "\n".join(comp_xml) + "\n    </ssd:Elements>\n"
        "    <ssd:Connections>\n" + "\n".join(conn_xml) + "\n    </ssd:Connections>\n"
        "  </ssd:System>\n" + enum_xml + "  <ssd:Units>\n" + "\n".join(unit_xml) + "\n  </ssd:Units>\n"
        f'  <ssd:DefaultExperiment startTime="0.0" stopTime={_a(_fmt_real(stop_time))}/>\n'
        "</ssd:SystemStructureDescription>\n"
    )


def scenario_parameters(scenario, algorithm: str | None = None, seed: int | None = None) -> list:
    """[(component, name, value)] of a scenario (and, given, an algorithm and a seed)."""
    cp = dict(scenario.controller, algorithm=algorithm or scenario.ssp_default_algorithm)
    pp = dict(scenario.plant, disturbance_onset=scenario.onset, seed=scenario.seed if seed is None else int(seed))
    return [("controller", k, v) for k, v in cp.items()] + [("plant", k, v) for k, v in pp.items()]


def ssv_xml(models: Models, name: str, params: list) -> str:
    """A parameter set in SSV 1.0 spelling: enumerations by item name, Booleans true/false."""
    lines, enums = [], {}
    for comp, var, value in params:
        v = models.variable(comp, var)
        full = f"{comp}.{var}"
        if v.type == "Real":
            body = f"<ssv:Real value={_a(_fmt_real(value))}/>"
        elif v.type == "Integer":
            body = f"<ssv:Integer value={_a(int(value))}/>"
        elif v.type == "Boolean":
            body = f'<ssv:Boolean value="{"true" if value else "false"}"/>'
        elif v.type == "Enumeration":
            items = {i.name: i.value for i in v.declaredType.items}
            if isinstance(value, str):
                item = value
            else:
                item = next(k for k, i in items.items() if int(i) == int(value))
            enums[v.declaredType.name] = items
            body = f"<ssv:Enumeration value={_a(item)} name={_a(v.declaredType.name)}/>"
        else:
            raise TypeError(f"{full}: parameters of type {v.type} are not written")
        lines.append(f"    <ssv:Parameter name={_a(full)}>{body}</ssv:Parameter>")
    enum_xml = ""
    if enums:
        parts = []
        for ename in sorted(enums):
            item_xml = "".join(f"<ssc:Item name={_a(k)} value={_a(int(v))}/>" for k, v in enums[ename].items())
            parts.append(f"    <ssc:Enumeration name={_a(ename)}>{item_xml}</ssc:Enumeration>")
        enum_xml = "  <ssv:Enumerations>\n" + "\n".join(parts) + "\n  </ssv:Enumerations>\n"
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<ssv:ParameterSet {NS} version="1.0" name={_a(name)}>\n'
        "  <ssv:Parameters>\n" + "\n".join(lines) + "\n  </ssv:Parameters>\n" + enum_xml + "</ssv:ParameterSet>\n"
    )


def write_ssp(path: str, controller_fmu: str, plant_fmu: str, scenarios: list, record: dict) -> str:
    """Writes the SSP deterministically; ``scenarios`` in order, the first is the default."""
    models = Models(controller_fmu, plant_fmu)
    entries = {}
    first = scenarios[0]
    pars = bound_parameters(scenarios)
    entries["SystemStructure.ssd"] = ssd_xml(models, record, first.name, first.duration, pars).encode()
    for sc in scenarios[1:]:
        entries[f"{sc.name}.ssd"] = ssd_xml(models, record, sc.name, sc.duration, pars).encode()
    for sc in scenarios:
        entries[f"resources/{sc.name}.ssv"] = ssv_xml(models, sc.name, scenario_parameters(sc)).encode()
    for comp, fmu in COMPONENTS:
        with open(models.paths[comp], "rb") as f:
            entries[f"resources/{fmu}"] = f.read()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with zipfile.ZipFile(tmp, "w") as zf:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            info.create_system = 3
            zf.writestr(info, entries[name])
    os.replace(tmp, path)
    return path


def fmpy_parameter_set(ssp_path: str, scenario_name: str, overrides: list | None = None) -> Any:
    """The scenario's parameter set read back from the package (``resources/<name>.ssv``), with
    ``overrides`` [(component, name, value)] applied, in the form ``simulate_ssp`` can apply."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssv

    with zipfile.ZipFile(ssp_path) as zf:
        fmus = {}
        tmp = tempfile.mkdtemp(prefix="quadsim-ssp-md-")
        try:
            for comp, fmu in COMPONENTS:
                zf.extract(f"resources/{fmu}", tmp)
                fmus[comp] = os.path.join(tmp, "resources", fmu)
            models = Models(fmus["controller"], fmus["plant"])
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    ps = read_ssv(ssp_path, resource=f"resources/{scenario_name}.ssv")
    values = {}
    for p in ps.parameters:
        values[p.name] = p.value
    for comp, name, value in overrides or []:
        values[f"{comp}.{name}"] = value
    out = ParameterSet(name=scenario_name)
    for full, value in values.items():
        comp, var = full.split(".", 1)
        v = models.variable(comp, var)
        if v.type == "Enumeration":
            items = {i.name: int(i.value) for i in v.declaredType.items}
            value = items[value] if isinstance(value, str) else int(value)
        elif v.type == "Boolean":
            if isinstance(value, str):
                value = value.strip().lower() in ("true", "1")
            value = 1.0 if value else 0.0
        elif v.type == "Integer":
            value = int(value)
        else:
            value = float(value)
        out.parameters.append(Parameter(name=full, type=v.type, value=value))
    return out


_TIME_IN_MESSAGE = re.compile(r"t = ([-+0-9.eE]+) s")


def fly_ssp(
    ssp_path: str, scenario, algorithm: str, duration: float, step: float, seed: int | None, extra: list | None = None
) -> Result:
    """Flies one algorithm of a scenario with ``fmpy.ssp.simulate_ssp`` and returns a
    :class:`quadsim.master.Result` on the master's time grid t_0 .. t_n (see the module doc for
    the realignment). fmpy records no row before its first step: the plant's outputs at t_0 are
    read from an instance of the package's own plant FMU given the same parameter set and
    initialised (they depend on the parameters only), so the result has the master's n + 1 rows
    and equals ``quadsim.master`` with ``coupling="fmpy-jacobi"`` bit for bit."""
    from fmpy.ssp.simulation import simulate_ssp

    # The scenario's parameters come from the package's .ssv; on top of them only what is
    # chosen per run: the algorithm, the seed, the scenario's per-algorithm parameters and the
    # command line's --set.
    overrides = [
        ("controller", "algorithm", algorithm),
        ("plant", "seed", scenario.seed if seed is None else int(seed)),
    ]
    per_alg = scenario.algorithm_params.get(algorithm, {})
    overrides += [("controller", k, v) for k, v in per_alg.get("controller", {}).items()]
    overrides += [("plant", k, v) for k, v in per_alg.get("plant", {}).items()]
    overrides += extra or []
    pset = fmpy_parameter_set(ssp_path, scenario.name, overrides)
    n_steps = int(round(duration / step))
    master.claim_logger_proxy()
    del master.ORPHAN_MESSAGES[:]
    tmpdir = tempfile.mkdtemp(prefix="quadsim-ssp-")
    old_tmp = tempfile.tempdir
    tempfile.tempdir = tmpdir  # fmpy extracts the SSP and the FMUs with mkdtemp()
    error = None
    wall0 = time.perf_counter()
    try:
        rows = simulate_ssp(ssp_path, start_time=0.0, stop_time=n_steps * step, step_size=step, parameter_set=pset)
    except Exception as e:  # FMICallException, or fmpy's own
        rows = None
        msgs = [m for (_, s, _, m) in master.ORPHAN_MESSAGES if s >= 2] or [str(e)]
        found = _TIME_IN_MESSAGE.search(msgs[-1])
        t = float(found.group(1)) if found else float("nan")
        fn = getattr(e, "function", None) or "simulate_ssp"
        unit = "controller" if "Controller" in msgs[-1] else ("plant" if "plant" in msgs[-1].lower() else "ssp")
        error = FmuError(unit, fn, t, msgs)
    finally:
        wall = time.perf_counter() - wall0
        tempfile.tempdir = old_tmp
        shutil.rmtree(tmpdir, ignore_errors=True)
    if rows is None:
        return Result(time=np.zeros(0), series={}, wall_seconds=wall, error=error)
    rows = rows[:n_steps]
    n = len(rows)
    from fmpy.ssp.ssd import read_ssd

    kinds = {}
    for comp in read_ssd(ssp_path).system.elements:
        for conn in comp.connectors:
            kinds[f"{comp.name}.{conn.name}"] = conn.kind
    plant_out = {full.split(".", 1)[1] for full, k in kinds.items() if k == "output" and full.startswith("plant.")}
    initial = _initial_plant_outputs(ssp_path, pset, sorted(plant_out))
    series = {}
    # Row k (labelled t_k) holds the values after step k: plant outputs y(t_{k+1}), controller
    # outputs of sample k. On the master's grid t_0 .. t_n: plant y(t_0) (read above), then row
    # k-1; controller row k (the last row's controller outputs are those of sample n-1, held, as
    # the master's).
    for full in rows.dtype.names[1:]:
        if kinds.get(full) != "output":
            continue  # inputs are copies of the outputs they are connected to; parameters are never read
        comp, var = full.split(".", 1)
        col = np.asarray(rows[full], dtype=np.float64)
        if comp == "plant":
            series[var] = np.concatenate([[initial[var]], col])
        else:
            key = "controller." + var if var in plant_out else var
            series[key] = np.concatenate([col[:n], col[n - 1 : n]])
    times = np.arange(n + 1) * step
    return Result(time=times, series=series, wall_seconds=wall)


def _initial_plant_outputs(ssp_path: str, pset: Any, names: list[str]) -> dict[str, float]:
    """The package's plant FMU's outputs ``names`` after initialisation with the plant's part of
    ``pset`` (fmpy's ParameterSet, as :func:`fly_ssp` hands it to ``simulate_ssp``)."""
    prefix = "plant."
    params = {p.name[len(prefix) :]: p.value for p in pset.parameters if p.name.startswith(prefix)}
    tmp = tempfile.mkdtemp(prefix="quadsim-ssp-plant-")
    slave = None
    try:
        with zipfile.ZipFile(ssp_path) as zf:
            zf.extract("resources/QuadrotorPlant.fmu", tmp)
        slave = master.Slave(os.path.join(tmp, "resources", "QuadrotorPlant.fmu"), "plant")
        slave.set_values(params)
        slave.initialize(0.0, None)
        return {name: float(slave.get(name)) for name in names}
    finally:
        if slave is not None:
            slave.close()
        shutil.rmtree(tmp, ignore_errors=True)


def default_path() -> str:
    from .build import FMU_DIR

    return os.path.join(FMU_DIR, SSP_NAME)


def ssp_inputs(controller_fmu: str, plant_fmu: str) -> list[str]:
    """What the package is written from: the FMUs, the scenario files, this module and the
    recorded variables (quadsim.record)."""
    from . import record
    from .scenarios import SCENARIO_DIR, ordered_names

    return [controller_fmu, plant_fmu, os.path.abspath(__file__), os.path.abspath(record.__file__)] + [
        os.path.join(SCENARIO_DIR, n + ".json") for n in ordered_names()
    ]


def ensure_ssp(controller_fmu: str, plant_fmu: str, path: str | None = None, force: bool = False) -> str:
    """Writes the SSP (all scenario files, case1 the default) if missing or out of date."""
    from .record import RECORD
    from .scenarios import load_all

    path = path or default_path()
    if not force and os.path.exists(path):
        newest = max(os.stat(p).st_mtime for p in ssp_inputs(controller_fmu, plant_fmu))
        if os.stat(path).st_mtime >= newest:
            return path
    return write_ssp(path, controller_fmu, plant_fmu, load_all(), RECORD)
