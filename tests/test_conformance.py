"""The conformance kit: reference data, checker, refdem's adapters and deliberately wrong laws.

refdem's adapters are checked exactly as another code would check itself: through the public
checker (``refdem.conformance``) and the ``refdem conformance`` command.
"""

from __future__ import annotations

import json
import math

import mpmath as mp
import pytest

from examples.conformance import shapely_overlap, wrong_laws
from refdem import conformance
from refdem.cli import main
from refdem.conformance_adapters import collision_adapter, contact_law, overlap_plain, overlap_vectorized
from refdem.verification.reference import make_collisions, make_contact_law

ENGINES = ["plain", "vectorized", "compiled"]
"""Engines whose whole collision run is checked (add "compiled" here once it exists)."""

CONTACT_CASES = conformance.load_kit("contact_law")["cases"]
COLLISION_CASES = conformance.load_kit("collision")["cases"]


# ------------------------------------------------------------------------ the reference data


def test_contact_law_kit_covers_the_model():
    assert len(CONTACT_CASES) >= 300
    assert {case["category"] for case in CONTACT_CASES} == {"convex", "cluster", "wall", "fixed"}
    parameters = [case["input"]["parameters"] for case in CONTACT_CASES]
    combinations = {(p["force_point"], p["area_rate"]) for p in parameters}
    assert combinations == {(f, a) for f in ("centroid", "chord_midpoint") for a in ("exact", "backward")}
    assert {p["characteristic_length"] for p in parameters} == {"cluster", "monomer"}
    assert any(p["damping_cap"] is not None for p in parameters)
    assert any(p["tangential_damping"] > 0 for p in parameters)
    for flag in ("cutoff", "capped", "sliding", "new_contact"):
        assert sum(case["regime"][flag] for case in CONTACT_CASES) >= 20, flag
    assert sum(not case["regime"]["sliding"] for case in CONTACT_CASES) >= 20
    assert sum(case["regime"]["approaching"] for case in CONTACT_CASES) >= 20
    assert sum(not case["regime"]["approaching"] for case in CONTACT_CASES) >= 20
    assert any(body["fixed"] and not body["wall"] for case in CONTACT_CASES for body in case["input"]["bodies"])


def test_contact_law_regimes_are_what_the_case_names_say():
    for case in CONTACT_CASES:
        regime, name = case["regime"], case["id"]
        assert regime["cutoff"] == name.endswith(("-cutoff", "-cutoff-just")), name
        assert regime["capped"] == name.endswith("-capped"), name
        if "-stick" in name:
            assert not regime["sliding"], name
        if "-slide" in name:
            assert regime["sliding"], name


def test_contact_law_reference_satisfies_the_law_identities():
    # 40-digit strings: the identities hold to ~1e-38 relative
    for case in CONTACT_CASES:
        values = case["decimal"]
        normal = mp.mpf(values["normal_force"])
        assert normal >= 0
        assert abs(normal - mp.mpf(values["elastic_force"]) - mp.mpf(values["damping_force"])) <= mp.mpf("1e-35") * (1 + normal)
        limit = case["input"]["parameters"]["friction"] * normal
        assert abs(mp.mpf(values["spring"])) <= limit * (1 + mp.mpf("1e-35"))
        assert abs(mp.mpf(values["tangential_force"])) <= limit * (1 + mp.mpf("1e-35"))
        for k in range(2):
            assert mp.mpf(values["force_p"][k]) == -mp.mpf(values["force_q"][k])


def test_contact_law_file_is_reproduced_byte_for_byte():
    text = make_contact_law.serialise(make_contact_law.build_reference_set())
    assert text == make_contact_law.OUTPUT_PATH.read_text(encoding="utf-8")


def test_collision_kit_covers_the_configurations():
    ids = {case["id"] for case in COLLISION_CASES}
    assert {f"squares-immobile-gamma-{g}" for g in (0.0, 0.1, 0.3, 0.5, 0.7, 0.9)} <= ids
    assert {"squares-free-gamma-0.0", "squares-free-gamma-0.9", "squares-mass-ratio-100-gamma-0.3"} <= ids
    oblique = [case for case in COLLISION_CASES if "dodecagon" in case["id"]]
    assert len(oblique) >= 2 and all(case["input"]["parameters"]["friction"] > 0 for case in oblique)
    for case in oblique:  # friction and off-centre forces change the spins
        bodies = case["input"]["bodies"]
        assert max(abs(case["expected"]["angular_velocity"][i] - bodies[i]["angular_velocity"])
                   for i in range(2) if bodies[i]["kind"] == "free") > 1.0, case["id"]


def test_collision_reference_agrees_with_the_one_dimensional_oracles():
    checked = 0
    for case in COLLISION_CASES:
        oracle = case["oracle"]
        if oracle is None:
            continue
        checked += 1
        # quadrature (mpmath) is exact to ~1e-15; the RK4 oracle to ~3e-9
        allowed = 1e-12 * oracle["value"] if oracle["quantity"] == "contact_time" else 1e-7
        assert abs(case["expected"][oracle["quantity"]] - oracle["value"]) <= allowed, case["id"]
    assert checked == 12


def test_collision_reference_is_reproduced_to_its_stated_uncertainty():
    # one case at the coarse tolerance only (a few seconds): the stored fine values must agree
    # within the stored uncertainty, which is exactly |fine - coarse|
    case = next(case for case in COLLISION_CASES if case["id"] == "squares-free-gamma-0.3")
    coarse = make_collisions.integrate(case["input"], make_collisions.COARSE_TOLERANCE)
    uncertainty = case["reference_uncertainty"]
    for name in ("contact_time", "restitution"):
        assert abs(coarse[name] - case["expected"][name]) <= 1.01 * uncertainty[name] + 1e-15 * abs(coarse[name]), name


@pytest.mark.slow
def test_collision_file_is_reproduced():
    text = make_collisions.serialise(make_collisions.build_reference_set())
    assert text == make_collisions.OUTPUT_PATH.read_text(encoding="utf-8")


# ------------------------------------------------------------------------ refdem passes the kit


@pytest.mark.parametrize("adapter", [overlap_plain, overlap_vectorized, shapely_overlap.shapely_overlap],
                         ids=["plain", "vectorized", "shapely-example"])
def test_overlap_adapters_pass_the_overlap_kit(adapter):
    report = conformance.check_overlap(adapter)
    assert report.passed, report.table()
    assert len(report.outcomes) == len(conformance.load_kit("overlap")["cases"])


def test_contact_law_adapter_passes_the_contact_law_kit():
    report = conformance.check_contact_law(contact_law)
    assert report.passed, report.table()
    assert report.worst.ratio < 0.01  # rounding only: far inside the 1e-12 relative tolerance


@pytest.mark.parametrize("engine", ENGINES)
def test_collision_adapter_passes_the_collision_kit(engine):
    report = conformance.check_collision(collision_adapter(engine))
    assert report.passed, report.table()


def test_command_line_prints_the_table_and_writes_the_report(tmp_path, capsys):
    report_path = tmp_path / "law.json"
    status = main(["conformance", "refdem.conformance_adapters:contact_law", "--report", str(report_path)])
    assert status == 0
    output = capsys.readouterr().out
    assert "contact_law.json" in output and f"{len(CONTACT_CASES):>6}  {len(CONTACT_CASES):>6}" in output
    report = json.loads(report_path.read_text())
    assert report["all_passed"] and report["cases"] == len(CONTACT_CASES) and report["failed_cases"] == []


def test_command_line_fails_a_wrong_law_and_names_its_cases(tmp_path, capsys):
    report_path = tmp_path / "wrong.json"
    status = main(["conformance", "examples.conformance.wrong_laws:no_damping_cutoff", "--report", str(report_path)])
    assert status == 1
    output = capsys.readouterr().out
    assert "FAILED 64 case(s)" in output and "dodecagons-0-cutoff:" in output
    assert set(json.loads(report_path.read_text())["failed_cases"]) == {
        case["id"] for case in CONTACT_CASES if case["regime"]["cutoff"]}


@pytest.mark.parametrize("arguments, message", [
    (["conformance", "no_colon"], "MODULE:FUNCTION"),
    (["conformance", "refdem.conformance:load_kit"], "give --kind"),
    (["conformance", "refdem.nosuchmodule:f", "--kind", "overlap"], "cannot import"),
    (["conformance", "refdem.conformance_adapters:contact_law", "--case", "nosuchcase"], "no such contact_law case"),
])
def test_command_line_refuses_bad_targets(arguments, message, capsys):
    assert main(arguments) == 2
    assert message in capsys.readouterr().err


# ------------------------------------------------------------------------ wrong implementations fail


def _failed(report):
    return {outcome.case_id for outcome in report.failures}


def test_line_of_centres_normal_fails_where_it_differs():
    report = conformance.check_contact_law(wrong_laws.line_of_centres_normal)
    expected = set()
    for case in CONTACT_CASES:
        body_p, body_q = case["input"]["bodies"]
        line = [body_q["centre_of_mass"][k] - body_p["centre_of_mass"][k] for k in range(2)]
        length = math.hypot(*line)
        normal = case["input"]["overlap"]["normal"]
        misalignment = math.hypot(line[0] / length - normal[0], line[1] / length - normal[1])
        if case["float64"]["normal_force"] > 0 and misalignment > 1e-9:
            expected.add(case["id"])
    assert len(expected) > 150
    assert _failed(report) == expected


def test_sum_of_lever_arms_fails_where_the_lever_arms_differ():
    report = conformance.check_contact_law(wrong_laws.sum_of_lever_arms_length)
    expected = set()
    for case in CONTACT_CASES:
        lever_p, lever_q = case["diagnostics"]["lever_arms"]
        walls = any(body["wall"] for body in case["input"]["bodies"])
        if not walls and abs(lever_p - lever_q) > 1e-9 * (lever_p + lever_q):
            expected.add(case["id"])
    assert len(expected) > 200
    assert _failed(report) == expected


def test_missing_damping_cutoff_fails_exactly_the_cutoff_cases():
    report = conformance.check_contact_law(wrong_laws.no_damping_cutoff)
    assert _failed(report) == {case["id"] for case in CONTACT_CASES if case["regime"]["cutoff"]}


def test_reduced_mass_ignoring_a_fixed_partner_fails_the_fixed_partner_cases():
    report = conformance.check_contact_law(wrong_laws.reduced_mass_ignoring_fixed_partner)
    # every damped contact with a fixed or driven body, except where the damping force does
    # not depend on m*: cut off (N = 0) or capped (F_diss = cap · F_el)
    expected = {case["id"] for case in CONTACT_CASES
                if any(body["fixed"] for body in case["input"]["bodies"])
                and not case["regime"]["cutoff"] and not case["regime"]["capped"]}
    assert len(expected) >= 40
    assert _failed(report) == expected


# ------------------------------------------------------------------------ the checker itself


def test_a_callable_that_raises_fails_its_cases_with_the_message():
    def broken(case_input):
        raise RuntimeError("not implemented for walls")

    report = conformance.check_contact_law(broken, cases=[CONTACT_CASES[0]["id"]])
    assert not report.passed
    assert report.worst.quantity == "call" and "not implemented for walls" in report.worst.message
    assert "failed" in report.table()


def test_a_result_without_a_required_field_fails():
    report = conformance.check_overlap(lambda p, q: {"area": 0.0}, cases=["catalogue-hexagram"])
    assert not report.passed and "lacks centroid, normal" in report.worst.message


def test_collision_tolerances_grow_with_the_time_step():
    case = COLLISION_CASES[0]
    small, large = conformance.collision_tolerances(case, 1e-7), conformance.collision_tolerances(case, 1e-5)
    assert all(large[name] > small[name] for name in small)
    exact = conformance.collision_tolerances(case, 0.0)
    assert exact["restitution"] == conformance.REFERENCE_UNCERTAINTY_FACTOR * case["reference_uncertainty"]["restitution"]


def test_a_collision_without_the_damping_cutoff_fails():
    # the same engine with N = F_el + F_diss allowed to pull: restitution 0.62 instead of 0.65
    from unittest import mock

    from refdem import contact

    ids = ["squares-free-gamma-0.3", "squares-free-gamma-0.0"]
    with mock.patch.object(contact, "normal_force", lambda elastic, dissipative: elastic + dissipative):
        report = conformance.check_collision(collision_adapter("vectorized"), cases=ids)
    assert _failed(report) == {"squares-free-gamma-0.3"}
    assert next(o for o in report.outcomes if o.case_id == "squares-free-gamma-0.3").quantity in ("restitution", "velocity")
