"""The two FMUs wired in an SSP (SSP 1.0 SystemStructure.ssd) and run by `fmpy.ssp.simulate_ssp`,
the route issue 5 takes: the variable names connect as they are. fmpy's SSP master steps every
component and then copies the connections (a one-step delay in both directions), unlike
scripts/fmu_cosim.py, which uses the PID's direct feedthrough; the two stay close."""

import importlib.util
import pathlib
import zipfile

import numpy as np
from fmpy.ssp.simulation import simulate_ssp

from fmu_helpers import names

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("fmu_cosim", ROOT / "scripts" / "fmu_cosim.py")
fmu_cosim = importlib.util.module_from_spec(spec)
spec.loader.exec_module(fmu_cosim)


def connectors(kind, variables):
    return "".join(f'<ssd:Connector name="{n}" kind="{kind}"><ssc:Real/></ssd:Connector>' for n in variables)


def connection(a, b, variable):
    return f'<ssd:Connection startElement="{a}" startConnector="{variable}" endElement="{b}" endConnector="{variable}"/>'


def write_ssp(path, plant_fmu, pid_fmu):
    readings = names("q_meas") + names("qdot_meas")
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="robot_loop"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="robot_loop">
    <ssd:Elements>
      <ssd:Component name="plant" source="resources/faultpid_plant.fmu">
        <ssd:Connectors>{connectors("input", names("u"))}{connectors("output", readings + names("q"))}</ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="pid" source="resources/faultpid_pid.fmu">
        <ssd:Connectors>{connectors("input", readings)}{connectors("output", names("u"))}</ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      {"".join(connection("plant", "pid", v) for v in readings)}
      {"".join(connection("pid", "plant", v) for v in names("u"))}
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(plant_fmu, "resources/faultpid_plant.fmu")
        z.write(pid_fmu, "resources/faultpid_pid.fmu")
    return path


def test_fmpy_ssp_runs_plant_and_pid(plant_fmu, pid_fmu, tmp_path):
    ssp = write_ssp(tmp_path / "robot_loop.ssp", plant_fmu, pid_fmu)
    result = simulate_ssp(str(ssp), stop_time=2.0, step_size=1e-3)
    assert len(result) >= 2000
    master = fmu_cosim.cosimulate(plant_fmu, pid_fmu, step=1e-3, stop=2.0)
    # Rows of simulate_ssp are recorded after each step at the step's start time.
    n = 2000
    ssp_q = np.column_stack([result[f"plant.q[{j}]"][:n] for j in (1, 2, 3)])
    master_q = np.column_stack([master[f"q[{j}]"][1:n + 1] for j in (1, 2, 3)])
    diff = float(np.max(np.abs(ssp_q - master_q)))
    print(f"fmpy.ssp (one-step-delay coupling) vs scripts/fmu_cosim.py (feedthrough): max |diff| q = {diff:.3e}")
    assert diff <= 2e-3
    assert abs(result["plant.q[1]"][n - 1] - np.pi / 2) < 0.2  # heading to the set-point
