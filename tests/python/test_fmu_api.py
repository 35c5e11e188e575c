"""The FMUs through fmpy's low-level API: directional derivatives against central differences of
the FMU itself, start values, FMU state (get/set, serialize), reset, simultaneous instances, and
every class of bad call (status and log message)."""

import subprocess
import sys

import numpy as np
import pytest
from ctypes import POINTER, byref, c_double, c_size_t, c_uint
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error, fmi2FMUstate, fmi2OK

from fmu_helpers import Instance, names

FMPY = [sys.executable, "-m", "fmpy"]


@pytest.fixture
def open_instances():
    created = []

    def make(path, kind="CoSimulation", instantiate=True):
        inst = Instance(path, kind)
        if instantiate:
            inst.instantiate()
        created.append(inst)
        return inst

    yield make
    for inst in created:
        inst.close()


def status_of(call, *args):
    try:
        call(*args)
    except FMICallException as e:
        return e.status
    return fmi2OK


# ---- directional derivatives --------------------------------------------------------------

def check_directional(inst, unknowns, knowns, get_unknowns, perturb):
    worst = 0.0
    for k in knowns:
        exact = inst.fmu.getDirectionalDerivative(inst.refs(unknowns), inst.refs([k]), [1.0])
        x0 = inst.get([k])[0]
        eps = 1e-6 * max(abs(x0), 1.0)
        perturb(k, x0 + eps)
        plus = np.array(get_unknowns())
        perturb(k, x0 - eps)
        minus = np.array(get_unknowns())
        perturb(k, x0)
        fd = (plus - minus) / (2 * eps)
        rel = np.abs(np.array(exact) - fd) / np.maximum(np.abs(fd), 1.0)
        worst = max(worst, float(rel.max()))
        assert np.all(rel <= 1e-6), (k, exact, fd)
    return worst


def test_plant_model_exchange_directional_derivatives(plant_fmu, open_instances):
    inst = open_instances(plant_fmu, "ModelExchange").init(start={"Fa[1,1]": 0.8, "Fp[2,1]": 0.3, "Fv[3,3]": 1.2})
    inst.fmu.enterContinuousTimeMode()
    x = np.array([0.4, 0.15, 0.22, 1.1, -0.3, 0.6])
    inst.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), 6)
    inst.set({"u[1]": 3.0, "u[3]": -1.0, "phi_a[1]": 0.2, "phi_p[1]": 0.01})
    derivatives = [v.name for v in inst.md.modelVariables if v.name.startswith("der(")]
    unknowns = derivatives + names("q_meas") + names("qdot_meas")
    states = names("q") + names("qdot")

    def perturb(name, value):
        if name in states:
            xs = np.array(inst.get(states))
            xs[states.index(name)] = value
            inst.fmu.setContinuousStates(xs.ctypes.data_as(POINTER(c_double)), 6)
        else:
            inst.set({name: value})

    knowns = states + names("u") + names("phi_p") + names("phi_v") + names("phi_a")
    worst = check_directional(inst, unknowns, knowns, lambda: inst.get(unknowns), perturb)
    print(f"plant ME: directional derivatives vs central differences, worst relative deviation {worst:.2e}")


@pytest.mark.parametrize("which", ["plant", "pid"])
def test_cosimulation_output_derivatives_wrt_inputs(which, plant_fmu, pid_fmu, open_instances):
    path = plant_fmu if which == "plant" else pid_fmu
    inst = open_instances(path).init()
    if which == "plant":
        inst.fmu.doStep(0.0, 0.01)
        inputs = names("u") + names("phi_p") + names("phi_v")
        outputs = names("q_meas") + names("qdot_meas")
    else:
        inst.set({"q_meas[1]": 0.3, "qdot_meas[2]": -0.2})
        inst.fmu.doStep(0.0, 0.01)
        inputs = names("q_meas") + names("qdot_meas")
        outputs = names("u")
    worst = check_directional(inst, outputs, inputs, lambda: inst.get(outputs), lambda n, v: inst.set({n: v}))
    print(f"{which} CS: output derivatives vs central differences, worst relative deviation {worst:.2e}")


# ---- start values -------------------------------------------------------------------------

def test_start_values_before_and_during_initialization_are_honoured(pid_fmu, plant_fmu, open_instances):
    pid = open_instances(pid_fmu)
    pid.fmu.setupExperiment(startTime=0.0)
    pid.set({"KP[1]": 200.0, "KD[1]": 10.0, "ups[1]": 0.1})       # in Instantiated
    pid.fmu.enterInitializationMode()
    pid.set({"KD[1]": 20.0, "q_meas[1]": 1.0, "qdot_meas[1]": 0.5})  # in InitializationMode: overrides
    pid.fmu.exitInitializationMode()
    u1 = pid.get(["u[1]"])[0]
    assert u1 == pytest.approx(-200.0 * (1.0 - np.pi / 2) - 20.0 * 0.5 - 50.0 * 0.1, rel=1e-15)
    plant = open_instances(plant_fmu, "ModelExchange").init(start={"q0[2]": 0.3, "qdot0[1]": -0.5})
    assert plant.get(["q[2]", "qdot[1]"]) == [0.3, -0.5]
    # Through simulate_fmu (fmpy applies them in both modes): the free fall starts at q0[2].
    result = simulate_fmu(str(plant_fmu), stop_time=1.0, start_values={"q0[2]": 0.3, "m3": 2.0},
                          output=["q[2]"])
    assert result["q[2]"][-1] == pytest.approx(0.3 - 9.81 / 2, rel=1e-9)


def test_unknown_start_value_names_are_an_error_with_validate(plant_fmu, tmp_path):
    bad = subprocess.run(FMPY + ["simulate", str(plant_fmu), "--validate", "--start-values", "no_such_var", "1",
                                 "--output-file", str(tmp_path / "r.csv")], capture_output=True, text=True)
    assert bad.returncode != 0
    assert "no_such_var" in bad.stdout + bad.stderr
    with pytest.raises(Exception, match="no_such_var"):
        simulate_fmu(str(plant_fmu), validate=True, start_values={"no_such_var": 1.0})
    good = subprocess.run(FMPY + ["simulate", str(plant_fmu), "--validate", "--start-values", "m2", "3",
                                  "--output-file", str(tmp_path / "r.csv")], capture_output=True, text=True)
    assert good.returncode == 0, good.stdout + good.stderr


# ---- FMU state, reset, several instances --------------------------------------------------

def steps(inst, start, count, amplitude=1.0):
    rows = []
    for k in range(start, start + count):
        t = k * 1e-3
        inst.set({"u[1]": amplitude * np.sin(5 * t), "u[2]": 34.335 + amplitude, "phi_v[1]": 0.01 * k})
        inst.fmu.doStep(t, 1e-3)
        rows.append(inst.get(names("q") + names("qdot") + names("qdot_meas")))
    return np.array(rows)


def test_state_get_set_and_serialization_round_trip_bit_exactly(plant_fmu, open_instances):
    inst = open_instances(plant_fmu).init()
    steps(inst, 0, 2)  # inside the RK4 start-up: the AB4 history must be saved too
    state = inst.fmu.getFMUState()
    blob = inst.fmu.serializeFMUState(state)
    assert blob[:8] == b"FPIDFMUS"
    ahead = steps(inst, 2, 400)
    inst.fmu.setFMUState(state)
    again = steps(inst, 2, 400)
    assert np.array_equal(ahead.view(np.uint64), again.view(np.uint64))
    restored = inst.fmu.deSerializeFMUstate(blob)
    inst.fmu.setFMUState(restored)
    assert np.array_equal(steps(inst, 2, 400).view(np.uint64), ahead.view(np.uint64))
    assert inst.fmu.serializeFMUState(restored) == blob
    inst.fmu.freeFMUState(state)
    inst.fmu.freeFMUState(restored)
    # Another instance resumes from the bytes identically.
    other = open_instances(plant_fmu)
    other.fmu.setFMUState(other.fmu.deSerializeFMUstate(blob))
    assert np.array_equal(steps(other, 2, 400).view(np.uint64), ahead.view(np.uint64))


def test_reset_and_two_instances_at_once(plant_fmu, open_instances):
    a = open_instances(plant_fmu).init()
    first = steps(a, 0, 300)
    a.fmu.reset()
    a.init()
    assert np.array_equal(steps(a, 0, 300), first)
    b = open_instances(plant_fmu).init(start={"m3": 2.0})
    c = open_instances(plant_fmu).init()
    interleaved_b, interleaved_c = [], []
    for k in range(300):
        interleaved_b.append(steps(b, k, 1, 2.0)[0])
        interleaved_c.append(steps(c, k, 1, 1.0)[0])
    assert np.array_equal(np.array(interleaved_c), first)
    assert not np.array_equal(np.array(interleaved_b), first)


# ---- bad calls ----------------------------------------------------------------------------

def expect_error(inst, status, needle, call, *args):
    got = status_of(call, *args)
    assert got == status, (got, inst.messages[-3:])
    assert needle in inst.last_message()[2], inst.last_message()
    assert inst.last_message()[0] == status


def test_bad_calls_return_error_and_log(plant_fmu, open_instances):
    inst = open_instances(plant_fmu)
    expect_error(inst, fmi2Error, "illegal call sequence", inst.fmu.doStep, 0.0, 1e-3)
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "unknown value reference 4242", inst.fmu.getReal, [4242])
    inst.fmu.reset()
    inst.init()
    # NULL array with a positive count, through the raw function.
    expect_error(inst, fmi2Error, "vr is NULL but its count is 3", inst.fmu.fmi2GetReal,
                 inst.fmu.component, None, 3, (c_double * 3)())
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "must be finite", inst.fmu.setReal, inst.refs(["u[1]"]), [float("nan")])
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "must be finite and > 0", inst.fmu.doStep, 0.0, 0.0)
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "must be finite and > 0", inst.fmu.doStep, 0.0, -1e-3)
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "cannot be set now", inst.fmu.setReal, inst.refs(["m2"]), [3.0])
    inst.fmu.reset()
    inst.set({"I1": -0.1})
    inst.fmu.enterInitializationMode()
    expect_error(inst, fmi2Error, "I1", inst.fmu.exitInitializationMode)
    # A state from a different FMU is refused.
    inst.fmu.reset()
    expect_error(inst, fmi2Error, "magic", inst.fmu.deSerializeFMUstate, b"not a state at all, definitely")

    me = open_instances(plant_fmu, "ModelExchange").init()
    me.fmu.enterContinuousTimeMode()
    x = (c_double * 4)()
    expect_error(me, fmi2Error, "nx = 4, but this FMU has 6", me.fmu.getContinuousStates, x, 4)


def test_wrong_guid_and_bad_fmu_type_fail_instantiation_with_a_message(plant_fmu, open_instances):
    inst = open_instances(plant_fmu, instantiate=False)
    inst.fmu.guid = "{00000000-0000-0000-0000-000000000000}"
    with pytest.raises(Exception, match="Failed to instantiate"):
        inst.instantiate()
    assert "GUID mismatch" in inst.last_message()[2]
    raw = open_instances(plant_fmu, instantiate=False)
    from ctypes import byref as _byref
    component = raw.fmu.fmi2Instantiate(b"x", 5, raw.md.guid.encode(), None, _byref(raw.callbacks), 0, 0)
    assert component is None
    assert "fmuType 5" in raw.last_message()[2]


# ---- the Integer parameter `integrator` ---------------------------------------------------

def test_integrator_set_get_integer_round_trip_and_errors(plant_fmu, open_instances):
    inst = open_instances(plant_fmu)
    variable = next(v for v in inst.md.modelVariables if v.name == "integrator")
    assert (variable.type, variable.causality, variable.variability, variable.initial) == \
        ("Integer", "parameter", "fixed", "exact")
    assert (variable.start, variable.min, variable.max, variable.unit) == ("1", "1", "2", None)
    vr = inst.refs(["integrator"])
    # Round trip before and during initialization, and after it (read-only).
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.setInteger(vr, [2])
    inst.fmu.enterInitializationMode()
    assert inst.fmu.getInteger(vr) == [2]
    inst.fmu.setInteger(vr, [1])
    assert inst.fmu.getInteger(vr) == [1]
    inst.fmu.setInteger(vr, [2])
    inst.fmu.exitInitializationMode()
    assert inst.fmu.getInteger(vr) == [2]
    # Fixed: not settable after initialization.
    expect_error(inst, fmi2Error, "can only be set before fmi2ExitInitializationMode", inst.fmu.setInteger, vr, [1])
    # Outside min/max: refused at set time, naming the variable.
    for bad in (0, 3):
        inst.fmu.reset()
        expect_error(inst, fmi2Error, "`integrator` must be in [1, 2]", inst.fmu.setInteger, vr, [bad])
    # The wrong type's accessor, both ways, names the variable and its vr.
    inst.fmu.reset()
    expect_error(inst, fmi2Error, f"`integrator` (vr {vr[0]}) is an Integer variable", inst.fmu.setReal, vr, [2.0])
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, f"`integrator` (vr {vr[0]}) is an Integer variable", inst.fmu.getReal, vr)
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "`m2`", inst.fmu.getInteger, inst.refs(["m2"]))
    assert "is a Real variable" in inst.last_message()[2]
    inst.fmu.reset()
    expect_error(inst, fmi2Error, "is a Real variable", inst.fmu.setInteger, inst.refs(["h"]), [1])
    # Boolean and String stay refused with a clear message.
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "no Boolean or String variables", inst.fmu.getBoolean, vr)
    inst.fmu.reset()
    expect_error(inst, fmi2Error, "no Boolean or String variables", inst.fmu.setBoolean, vr, [True])


def test_integrator_3_through_fmpy_start_values_fails_with_a_message(plant_fmu, tmp_path):
    bad = subprocess.run(FMPY + ["simulate", str(plant_fmu), "--start-values", "integrator", "3",
                                 "--output-file", str(tmp_path / "r.csv")], capture_output=True, text=True)
    assert bad.returncode != 0
    assert "fmi2SetInteger: `integrator` must be in [1, 2]" in bad.stdout + bad.stderr, bad.stdout + bad.stderr
    for value in (0, 3):
        messages = []
        with pytest.raises(FMICallException, match="fmi2SetInteger"):
            simulate_fmu(str(plant_fmu), start_values={"integrator": value},
                         logger=lambda *args: messages.append(args))
        logged = [m[4].decode() for m in messages if m[2] == fmi2Error]
        assert any(f"`integrator` must be in [1, 2] (its min/max), got {value}" in m for m in logged), messages
    good = subprocess.run(FMPY + ["simulate", str(plant_fmu), "--validate", "--start-values", "integrator", "2",
                                  "--output-file", str(tmp_path / "r.csv")], capture_output=True, text=True)
    assert good.returncode == 0, good.stdout + good.stderr


def test_validate_fmu_reports_no_problems_with_the_integer(plant_fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(plant_fmu))
    print(f"fmpy validate_fmu(faultpid_plant.fmu): {len(problems)} problems")
    assert problems == []


def test_rk4_mode_state_serialization_round_trips_bit_exactly(plant_fmu, open_instances):
    inst = open_instances(plant_fmu).init(start={"integrator": 2})
    steps(inst, 0, 3)
    state = inst.fmu.getFMUState()
    blob = inst.fmu.serializeFMUState(state)
    ahead = steps(inst, 3, 400)
    inst.fmu.setFMUState(state)
    assert np.array_equal(steps(inst, 3, 400).view(np.uint64), ahead.view(np.uint64))
    inst.fmu.freeFMUState(state)
    # A fresh instance (default integrator = 1) restored from the bytes continues in RK4 mode.
    other = open_instances(plant_fmu)
    restored = other.fmu.deSerializeFMUstate(blob)
    other.fmu.setFMUState(restored)
    assert other.get_int(["integrator"]) == [2]
    assert other.fmu.serializeFMUState(restored) == blob
    assert np.array_equal(steps(other, 3, 400).view(np.uint64), ahead.view(np.uint64))
    other.fmu.freeFMUState(restored)
    # And it is not what AB4 does.
    ab4 = open_instances(plant_fmu).init()
    steps(ab4, 0, 3)
    assert not np.array_equal(steps(ab4, 3, 400), ahead)


# ---- log categories, optional functions, model-exchange call sequences (issue 12) ---------

CATEGORIES = ["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logAll"]


def drain(inst):
    messages = list(inst.messages)
    inst.messages.clear()
    return messages


@pytest.mark.parametrize("which", ["plant", "pid"])
def test_debug_logging_and_log_categories_through_the_logger(which, plant_fmu, pid_fmu, open_instances):
    """fmi2SetDebugLogging with the <LogCategories> that fmpy reads from modelDescription.xml,
    observed through fmpy's logger callback: each category is accepted; debug logging on (all,
    logEvents or logAll) sends the mode changes of initialization under logEvents; off, or only
    logStatusError / logStatusWarning, silences them while errors still arrive under
    logStatusError (documented: errors are always logged); an unknown category is fmi2Error naming
    it; NULL categories with n > 0 or a NULL entry are fmi2Error; fmi2Reset restores loggingOn of
    fmi2Instantiate (false). Statuses, categories and substrings: no tolerance."""
    from ctypes import c_char_p

    inst = open_instances(plant_fmu if which == "plant" else pid_fmu)
    assert [c.name for c in inst.md.logCategories] == CATEGORIES
    inst.init()
    assert drain(inst) == [], "instantiated with loggingOn = false"
    for name in CATEGORIES:
        inst.fmu.setDebugLogging(True, [name])
    inst.fmu.setDebugLogging(True, CATEGORIES)
    counts = {}
    for on, categories, events_expected in [
        (True, [], True), (True, ["logEvents"], True), (True, ["logAll"], True),
        (True, ["logStatusError"], False), (True, ["logStatusWarning"], False),
        (False, [], False), (False, ["logEvents"], False),
    ]:
        inst.fmu.reset()
        inst.fmu.setDebugLogging(on, categories)
        drain(inst)
        inst.init()
        events = drain(inst)
        if events_expected:
            assert len(events) >= 2 and all(m[:2] == (fmi2OK, "logEvents") for m in events), events
            assert any("entered initialization mode" in m[2] for m in events), events
        else:
            assert events == [], (on, categories, events)
        counts[(on, tuple(categories))] = len(events)
        assert status_of(inst.fmu.doStep, 3.0, 1e-3) == fmi2Error
        errors = drain(inst)
        assert len(errors) == 1 and errors[0][:2] == (fmi2Error, "logStatusError"), errors
        assert "currentCommunicationPoint = 3" in errors[0][2]
    print(f"{which}: event messages during initialization per setting: {counts}")
    # fmi2Reset restores loggingOn = false.
    inst.fmu.reset()
    inst.fmu.setDebugLogging(True, [])
    inst.fmu.reset()
    drain(inst)
    inst.init()
    assert drain(inst) == []
    # Unknown category, NULL array, NULL entry.
    expect_error(inst, fmi2Error, "unknown log category `logEverything` (known: " + ", ".join(CATEGORIES) + ")",
                 inst.fmu.setDebugLogging, True, ["logEvents", "logEverything"])
    assert inst.last_message()[1] == "logStatusError"
    inst.fmu.reset()
    expect_error(inst, fmi2Error, "categories is NULL but its count is 2",
                 inst.fmu.fmi2SetDebugLogging, inst.fmu.component, 1, 2, None)
    inst.fmu.reset()
    entries = (c_char_p * 2)(b"logEvents", None)
    expect_error(inst, fmi2Error, "a category is NULL", inst.fmu.fmi2SetDebugLogging, inst.fmu.component, 1, 2, entries)


@pytest.mark.parametrize("which", ["plant", "pid"])
def test_cosimulation_optional_functions_and_status_inquiries(which, plant_fmu, pid_fmu, open_instances):
    """What the CS interface declares, checked against what it does: fmpy reads
    canInterpolateInputs = false and maxOutputDerivativeOrder = 0, and fmi2GetRealOutputDerivatives
    / fmi2SetRealInputDerivatives are fmi2Error "not supported"; every status kind that the FMU
    cannot give is fmi2Discard (FMI 2.0 §4.2.3), fmi2LastSuccessfulTime is the time reached and
    fmi2Terminated false; fmi2GetString/fmi2SetString refuse (no String variables). Statuses and
    messages: no tolerance; the time is an exact sum of the steps taken."""
    from fmpy.fmi2 import (fmi2Discard, fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2PendingStatus,
                           fmi2Terminated)

    inst = open_instances(plant_fmu if which == "plant" else pid_fmu)
    cs = inst.md.coSimulation
    assert (cs.canInterpolateInputs, cs.maxOutputDerivativeOrder) == (False, 0)
    output = "q[1]" if which == "plant" else "u[1]"
    inst.init()
    expect_error(inst, fmi2Error, "not supported (maxOutputDerivativeOrder is 0)",
                 inst.fmu.getRealOutputDerivatives, inst.refs([output]), [1])
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "not supported (canInterpolateInputs is false",
                 inst.fmu.setRealInputDerivatives, inst.refs([output]), [1], [0.0])
    inst.fmu.reset()
    inst.init()
    inst.fmu.doStep(0.0, 0.5e-3)
    inst.fmu.doStep(0.5e-3, 1.5e-3)
    assert inst.fmu.getRealStatus(fmi2LastSuccessfulTime) == 0.5e-3 + 1.5e-3
    assert inst.fmu.getBooleanStatus(fmi2Terminated) is False
    inst.fmu.setDebugLogging(True, [])
    discarded = []
    for kind in (fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated):
        calls = [("fmi2GetStatus", inst.fmu.getStatus), ("fmi2GetIntegerStatus", inst.fmu.getIntegerStatus),
                 ("fmi2GetStringStatus", inst.fmu.getStringStatus)]
        if kind != fmi2LastSuccessfulTime:
            calls.append(("fmi2GetRealStatus", inst.fmu.getRealStatus))
        if kind != fmi2Terminated:
            calls.append(("fmi2GetBooleanStatus", inst.fmu.getBooleanStatus))
        for name, call in calls:
            expect_error(inst, fmi2Discard, f"{name}: status kind {kind} is not available", call, kind)
            assert inst.last_message()[1] == "logStatusDiscard"
            discarded.append((name, kind))
    assert len(discarded) == 18
    inst.fmu.doStep(2e-3, 1e-3)  # a discard leaves the instance stepping
    expect_error(inst, fmi2Error, "7 is not an fmi2StatusKind", inst.fmu.getIntegerStatus, 7)
    inst.fmu.reset()
    inst.init()
    expect_error(inst, fmi2Error, "fmi2GetString: `time` (vr 0) is a Real variable; this FMU has no Boolean or String",
                 inst.fmu.getString, [0])
    inst.fmu.reset()
    expect_error(inst, fmi2Error, "fmi2SetString: unknown value reference 65000", inst.fmu.setString, [65000], ["x"])
    print(f"{which}: {len(discarded)} status inquiries discarded, LastSuccessfulTime exact")


def me_instance(path, open_instances):
    inst = open_instances(path, "ModelExchange")
    n = inst.md.numberOfContinuousStates
    return inst, n, (c_double * n)()


@pytest.mark.parametrize("which", ["plant", "pid"])
def test_model_exchange_bad_call_sequences_through_fmpy(which, plant_fmu, pid_fmu, open_instances):
    """Model-exchange call sequences through fmpy's FMU2Model against the FMI 2.0 state table:
    fmi2GetDerivatives in Instantiated and Initialization Mode, fmi2SetTime in Initialization Mode,
    fmi2NewDiscreteStates in Continuous-Time Mode, fmi2CompletedIntegratorStep in Event Mode,
    fmi2SetContinuousStates with a wrong nx, fmi2EnterEventMode after fmi2Terminate, fmi2DoStep on
    an ME instance: each fmi2Error with a logged message under logStatusError. Allowed by the
    table, and OK: fmi2GetDerivatives in Event Mode and after fmi2Terminate,
    fmi2GetNominalsOfContinuousStates in Instantiated (n ones: no nominal declared). After an error
    the getters answer (the states set before it; after an error in Instantiated too), setters are refused, fmi2SetFMUstate of an
    earlier state and fmi2Reset recover. Statuses, messages, exact copies: no tolerance."""
    from ctypes import c_int, c_void_p

    inst, n, buf = me_instance(plant_fmu if which == "plant" else pid_fmu, open_instances)
    assert n == (6 if which == "plant" else 3)
    nominal = (c_double * n)()
    inst.fmu.getNominalsOfContinuousStates(nominal, n)
    assert list(nominal) == [1.0] * n
    expect_error(inst, fmi2Error, "fmi2GetDerivatives: illegal call sequence (not allowed in mode Instantiated)",
                 inst.fmu.getDerivatives, buf, n)
    assert inst.last_message()[1] == "logStatusError"
    inst.fmu.getDerivatives(buf, n)  # the Error state allows it (an error before initialization too)
    inst.fmu.reset()
    inst.fmu.enterInitializationMode()
    expect_error(inst, fmi2Error, "not allowed in mode InitializationMode", inst.fmu.getDerivatives, buf, n)
    inst.fmu.reset()
    inst.fmu.enterInitializationMode()
    expect_error(inst, fmi2Error, "fmi2SetTime: illegal call sequence (not allowed in mode InitializationMode)",
                 inst.fmu.setTime, 0.1)
    inst.fmu.reset()
    inst.init()
    inst.fmu.getDerivatives(buf, n)  # Event Mode: allowed
    expect_error(inst, fmi2Error, "fmi2CompletedIntegratorStep: illegal call sequence (not allowed in mode EventMode)",
                 inst.fmu.completedIntegratorStep)
    inst.fmu.reset()
    inst.init()
    inst.fmu.enterContinuousTimeMode()
    expect_error(inst, fmi2Error, "fmi2NewDiscreteStates: illegal call sequence (not allowed in mode ContinuousTimeMode)",
                 inst.fmu.newDiscreteStates)
    inst.fmu.reset()
    inst.init()
    inst.fmu.enterContinuousTimeMode()
    expect_error(inst, fmi2Error, f"nx = {n - 1}, but this FMU has {n} continuous states",
                 inst.fmu.setContinuousStates, buf, n - 1)
    inst.fmu.reset()
    inst.init()
    inst.fmu.terminate()
    inst.fmu.getDerivatives(buf, n)  # allowed after terminate
    expect_error(inst, fmi2Error, "fmi2EnterEventMode: illegal call sequence (not allowed in mode Terminated)",
                 inst.fmu.enterEventMode)
    inst.fmu.reset()
    inst.init()
    do_step = inst.fmu.dll.fmi2DoStep
    do_step.argtypes, do_step.restype = [c_void_p, c_double, c_double, c_int], c_int
    assert do_step(inst.fmu.component, 0.0, 1e-3, 1) == fmi2Error
    assert "fmi2DoStep: only available for CoSimulation" in inst.last_message()[2]
    # The Error state entered in Continuous-Time Mode, and the ways out.
    inst.fmu.reset()
    inst.init()
    inst.fmu.enterContinuousTimeMode()
    x = (c_double * n)(*[0.1 * (i + 1) for i in range(n)])
    inst.fmu.setContinuousStates(x, n)
    saved = inst.fmu.getFMUstate()
    expect_error(inst, fmi2Error, "illegal call sequence", inst.fmu.newDiscreteStates)
    back = (c_double * n)()
    inst.fmu.getContinuousStates(back, n)
    assert list(back) == list(x)
    inst.fmu.getDerivatives(buf, n)
    first_input = next(v.name for v in inst.md.modelVariables if v.causality == "input")
    expect_error(inst, fmi2Error, "fmi2SetReal: illegal call sequence (not allowed in mode Error)",
                 inst.fmu.setReal, inst.refs([first_input]), [0.0])
    inst.fmu.setFMUstate(saved)
    inst.fmu.setTime(0.01)
    assert inst.fmu.completedIntegratorStep() == (False, False)
    inst.fmu.freeFMUState(saved)
    expect_error(inst, fmi2Error, "illegal call sequence", inst.fmu.enterContinuousTimeMode)
    inst.fmu.reset()
    inst.init()
    inst.fmu.enterContinuousTimeMode()
    inst.fmu.getDerivatives(buf, n)
    print(f"{which}: ME bad sequences all fmi2Error with a message; nominals {list(nominal)}")
