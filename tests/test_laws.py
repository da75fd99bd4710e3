"""Constitutive laws of the string: derived from their energy, registered by name, added by a plugin.

The built-in laws' closed forms agree with what the base class derives from their energies by AD; a law
given only by its energy gets ``N = W'``, the slope and the inverse law to round-off; the plugin of
``examples/plugin_law`` is found through the real entry-point API (a ``*.dist-info`` written into a temporary
folder on ``sys.path``) and plans as the linear law when its cubic stiffness is zero; unknown names and
parameters are refused with one line naming the key.
"""

import pickle
import sys
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ffcontrol.cli import main
from ffcontrol.planner import plan
from ffcontrol.scene import SceneError, load_scene
from flexible.models import laws
from flexible.models.base import Continuum1D
from flexible.models.laws import HyperelasticLaw, LinearLaw, StringLaw, law_names, make_law, register_law
from flexible.models.string import String

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "examples" / "plugin_law"
PLUGIN_SCENE = PLUGIN / "stiffening_string.toml"
SMALL = ["rope.elements=8", "time.elements=40"]


class Quartic(StringLaw):
    """A law given only by its energy, with a logarithm so that every derivative is exercised."""

    def __init__(self, EA, c=0.3):
        super().__init__(EA)
        self.c = float(c)

    def energy(self, v):
        return self.EA / 2 * (v - 1) ** 2 + self.c * self.EA * ((v - 1) ** 4 / 4 + v - 1 - ca.log(v))

    # by hand, only to check the base class
    def hand(self, v):
        N = self.EA * (v - 1) + self.c * self.EA * ((v - 1) ** 3 + 1 - 1 / v)
        dN = self.EA + self.c * self.EA * (3 * (v - 1) ** 2 + 1 / v**2)
        return N, dN


class Softening(StringLaw):
    """N = EA (v - 1) - EA (v - 1)^3: its slope vanishes at v = 1 + 1/sqrt(3)."""

    def energy(self, v):
        return self.EA / 2 * (v - 1) ** 2 - self.EA / 4 * (v - 1) ** 4


class Clipped(StringLaw):
    """An energy with a condition: no symbolic expression of its tension outside CasADi."""

    def energy(self, v):
        return self.EA / 2 * (v - 1) ** 2 + self.EA * ca.fmax(v - 1, 0) ** 3


@pytest.fixture
def registry(monkeypatch):
    """The registry as it is, restored afterwards (entry points read again on both sides)."""
    monkeypatch.setattr(laws, "_registered", dict(laws._registered))
    laws._plugins.cache_clear()
    yield
    laws._plugins.cache_clear()


def _dist_info(folder, name, entry_points):
    info = folder / f"{name.replace('-', '_')}-0.1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1.0\n")
    lines = "".join(f"{k} = {v}\n" for k, v in entry_points.items())
    (info / "entry_points.txt").write_text(f"[ffcontrol.laws]\n{lines}")


@pytest.fixture
def plugin(registry, tmp_path, monkeypatch):
    """The plugin of examples/plugin_law as if installed, and a broken one beside it."""
    _dist_info(tmp_path, "ffcontrol-stiffening-law", {"stiffening": "ffcontrol_stiffening:StiffeningLaw"})
    _dist_info(tmp_path, "ffcontrol-broken-law", {"brokenlaw": "ffcontrol_no_such_module:Law"})
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(PLUGIN / "src"))
    monkeypatch.delitem(sys.modules, "ffcontrol_stiffening", raising=False)
    laws._plugins.cache_clear()
    yield
    sys.modules.pop("ffcontrol_stiffening", None)


# ---- laws derived from their energy ------------------------------------------------------------------


@pytest.mark.parametrize("cls", [HyperelasticLaw, LinearLaw])
def test_closed_forms_equal_the_derived_law(cls):
    law = cls(7.0)
    v = np.linspace(0.4, 3.0, 53)
    N, dN = law.tension_and_slope(v)
    N_ad, dN_ad = StringLaw.tension_and_slope(law, v)
    np.testing.assert_allclose(N, N_ad, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(dN, dN_ad, rtol=1e-13)
    np.testing.assert_allclose(law.tension(v), StringLaw.tension(law, v), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(law.stored_energy(v), StringLaw.stored_energy(law, v), rtol=1e-12, atol=1e-14)
    for a, b in zip(law.wave_speed_factors(v), StringLaw.wave_speed_factors(law, v)):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)
    tensions = np.linspace(-3.0, 30.0, 34)
    np.testing.assert_allclose(
        law.stretch_for_tension(tensions), StringLaw.stretch_for_tension(law, tensions), rtol=1e-14
    )
    np.testing.assert_allclose(StringLaw.tension_expression(law, v, np), N, rtol=1e-13, atol=1e-13)


def test_a_law_given_by_its_energy_alone():
    law = Quartic(4.0)
    law.check()
    v = np.linspace(0.3, 2.5, 41).reshape(1, -1, 1)  # any shape
    N, dN = law.tension_and_slope(v)
    hand_N, hand_dN = law.hand(v)
    assert N.shape == v.shape
    np.testing.assert_allclose(N, hand_N, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(dN, hand_dN, rtol=1e-13)
    assert law.tension(1.7) == pytest.approx(float(law.hand(1.7)[0]), rel=1e-14)
    law.tension(np.ones(1))  # the arrays' path and the scalars' do not share their buffers
    assert law.tension(1.3) == pytest.approx(float(law.hand(1.3)[0]), rel=1e-14)
    # the inverse law to round-off, under tension and compression; unknown tensions stay unknown
    tensions = np.array([-2.5, -0.1, 0.0, 1e-9, 0.7, 12.0, 400.0, np.nan])
    stretch = law.stretch_for_tension(tensions)
    np.testing.assert_allclose(law.tension(stretch[:-1]), tensions[:-1], rtol=1e-13, atol=1e-13)
    assert np.isnan(stretch[-1])
    c1, c2 = law.wave_speed_factors(v)
    np.testing.assert_allclose(c1, hand_dN / 4.0, rtol=1e-13)
    np.testing.assert_allclose(c2, hand_N / (v * 4.0), rtol=1e-13, atol=1e-13)
    # the expression Exudyn's symbolic springs receive, rewritten from CasADi's
    np.testing.assert_allclose(law.tension_expression(v, np), hand_N, rtol=1e-13, atol=1e-13)
    assert Clipped(1.0).tension_expression(1.0, np) is None
    # a process pool sends laws to its workers
    again = pickle.loads(pickle.dumps(law))
    assert again.tension(1.3) == law.tension(1.3)


def test_the_string_delegates_to_its_law(registry):
    register_law("quartic", Quartic)
    model = String(3.0, 2.0, 1.0, [0.0, -9.81], law="quartic", law_parameters={"c": 0.5})
    assert model.law == "quartic" and model.constitutive_law.c == 0.5
    rng = np.random.default_rng(3)
    p = rng.normal(size=(30, 2))
    p *= (1.1 + rng.random((30, 1))) / np.linalg.norm(p, axis=1, keepdims=True)
    for fast, exact in zip(model.tangent(0 * p, p), Continuum1D.tangent(model, 0 * p, p)):
        np.testing.assert_allclose(fast, exact, rtol=1e-12, atol=1e-12)
    v = np.linalg.norm(p, axis=1)
    speeds = model.wave_speeds(0 * p, p)
    c_long, c_trans = model.analytic_wave_speeds(v)
    np.testing.assert_allclose(speeds[:, 1], c_long, rtol=1e-12)
    np.testing.assert_allclose(speeds[:, 0], c_trans, rtol=1e-12)


def test_optimal_control_force_is_the_planners_for_any_law(registry):
    """The CasADi internal force of the OCP baseline takes the law's own expression, or differentiates the
    energy where the tension has a condition in it."""
    from flexible.sequential.optimal_control import string_internal_force
    from flexible.semidiscrete import internal_force

    register_law("quartic", Quartic)
    register_law("clipped", Clipped)
    X = np.stack([np.zeros(11), -np.linspace(0.0, 1.3, 11)], axis=1)
    X += 0.05 * np.random.default_rng(0).standard_normal(X.shape)
    for law in ("quartic", "clipped"):
        model = String(3.0, 1.5, 1.0, [0.0, -9.81], law=law)
        F = np.asarray(string_internal_force(model, 10)(X.ravel())).reshape(X.shape)
        np.testing.assert_allclose(F, internal_force(model, np.linspace(0, 1, 11), X), rtol=1e-12, atol=1e-12)


def test_laws_that_cannot_be_inverted_or_are_not_stress_free_are_refused(registry):
    law = Softening(1.0)
    law.check()
    assert law.stretch_for_tension(np.array([0.2]))[0] == pytest.approx(1.20915, abs=1e-5)
    with pytest.raises(ValueError, match="not invertible"):
        law.stretch_for_tension(np.array([0.5]))  # beyond its largest tension, 2 / (3 sqrt 3)
    register_law("prestressed", lambda EA: type("P", (StringLaw,), {"energy": lambda self, v: EA * v})(EA))
    with pytest.raises(ValueError, match=r"law 'prestressed'.*N\(1\) = 2"):
        make_law("prestressed", 2.0)
    register_law("buckling", lambda EA: type("B", (StringLaw,), {"energy": lambda self, v: -EA / 2 * (v - 1) ** 2})(EA))
    with pytest.raises(ValueError, match=r"law 'buckling'.*N'\(1\) = -2"):
        make_law("buckling", 2.0)


# ---- the registry ------------------------------------------------------------------------------------


def test_registry_names_laws_and_parameters(registry):
    assert law_names()[:2] == ("hyperelastic", "linear")
    register_law("quartic", Quartic)
    assert "quartic" in law_names()
    law = make_law("quartic", 2.0, c=0.1)
    assert isinstance(law, Quartic) and law.name == "quartic" and law.parameters == {"c": 0.1}
    with pytest.raises(ValueError, match=r"unknown law 'cubic' \(known: hyperelastic, linear, .*quartic"):
        make_law("cubic", 1.0)
    with pytest.raises(ValueError, match=r"law 'quartic' has no parameter 'd' \(its parameters: c\)"):
        make_law("quartic", 1.0, d=1.0)
    with pytest.raises(ValueError, match=r"law 'linear' has no parameter 'EA3' \(its parameters: none\)"):
        make_law("linear", 1.0, EA3=1.0)
    with pytest.raises(ValueError, match="built in"):
        register_law("linear", Quartic)
    with pytest.raises(ValueError, match="EA must be a positive number"):
        make_law("hyperelastic", -1.0)


def test_plugin_found_through_its_entry_point(plugin):
    names = law_names()
    assert "stiffening" in names and "brokenlaw" in names
    law = make_law("stiffening", 10.0, EA3=40.0)
    assert type(law).__module__ == "ffcontrol_stiffening"
    v = np.linspace(0.5, 2.0, 16)
    np.testing.assert_allclose(law.tension(v), 10.0 * (v - 1) + 40.0 * (v - 1) ** 3, rtol=1e-13, atol=1e-13)
    with pytest.raises(ValueError, match="law 'stiffening' needs the parameter EA3"):
        make_law("stiffening", 10.0)
    with pytest.raises(ValueError, match=r"law 'stiffening': EA3 must be a finite number >= 0 \(got -1.0\)"):
        make_law("stiffening", 10.0, EA3=-1.0)
    # a broken plugin: one line naming it, and only when its law is asked for
    with pytest.raises(ValueError) as info:
        make_law("brokenlaw", 1.0)
    assert "plugin ffcontrol-broken-law (ffcontrol_no_such_module:Law) cannot be loaded (ModuleNotFoundError" in str(
        info.value
    )
    assert "\n" not in str(info.value)
    load_scene(ROOT / "examples" / "ex4_24_string_line.toml")


def test_plugin_law_plans_as_linear_law_without_its_cubic_term(plugin):
    linear = plan(load_scene(PLUGIN_SCENE, SMALL + ['rope.law="linear"', "rope.law_parameters={}"]))
    zero = plan(load_scene(PLUGIN_SCENE, SMALL + ["rope.law_parameters.EA3=0.0"]))
    stiff = plan(load_scene(PLUGIN_SCENE, SMALL))
    scale = np.abs(linear.u).max()
    assert np.abs(zero.u - linear.u).max() <= 1e-10 * scale
    assert np.abs(stiff.u - linear.u).max() > 1e-3 * scale


def test_plugin_scene_plans_and_verifies(plugin, tmp_path, capfd):
    code = main(
        [
            "plan",
            str(PLUGIN_SCENE),
            "--out",
            str(tmp_path / "out"),
            "--verify",
            *[a for s in SMALL for a in ("--set", s)],
        ]
    )
    out, err = capfd.readouterr()
    assert code == 0, err
    assert "verification passed" in out


def test_verifier_chain_without_a_symbolic_tension():
    """A law whose tension has a condition: the chain's springs evaluate it in Python."""
    import exudyn as exu

    from ffcontrol.verify.rope import add_chain

    law = Clipped(2.0)
    mbs = exu.SystemContainer().AddSystem()
    X0 = np.array([[0.0, 0.0], [0.0, -0.5], [0.0, -1.0]])
    _, _, tension = add_chain(mbs, X0, np.ones(3), 0.5, law, [0.0, -9.81])
    assert callable(tension)
    assert tension(mbs, 0.0, 0, 0.1, 0.0, 4.0, 0.0, 0.0) == pytest.approx(float(law.tension(1.2)), rel=1e-14)


# ---- scenes ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "overrides, key, text",
    [
        (['rope.law="neo-hookean"'], "rope.law", "must be one of hyperelastic, linear"),
        (["rope.law_parameters.EA3=2.0"], "rope.law_parameters", "law 'hyperelastic' has no parameter 'EA3'"),
        (["rope.law_parameters={EA3 = true}"], "rope.law_parameters", "EA3 must be a finite number"),
        (["rope.law_parameters=[1.0]"], "rope.law_parameters", "must be a table of numbers"),
    ],
)
def test_unknown_law_or_parameter_refused_in_one_line(tmp_path, capfd, example, overrides, key, text):
    with pytest.raises(SceneError, match=f"^{key}: .*{text}"):
        load_scene(example("ex4_24_string_line"), overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code = main(["check", str(example("ex4_24_string_line")), *[a for o in overrides for a in ("--set", o)]])
    _, err = capfd.readouterr()
    assert code == 2 and err.count("\n") == 1 and f": {key}: " in err, err


def test_plugin_scene_needs_its_plugin_and_parameters(plugin, tmp_path, capfd):
    scene = load_scene(PLUGIN_SCENE)
    assert scene["rope.law"] == "stiffening" and scene["rope.law_parameters"] == {"EA3": 40.0}
    for overrides, key, text in (
        (["rope.law_parameters={}"], "rope.law", "needs the parameter EA3"),
        (["rope.law_parameters.EA3=-2.0"], "rope.law_parameters", "EA3 must be"),
        (['rope.law="brokenlaw"', "rope.law_parameters={}"], "rope.law", "plugin ffcontrol-broken-law"),
    ):
        code = main(["check", str(PLUGIN_SCENE), *[a for o in overrides for a in ("--set", o)]])
        _, err = capfd.readouterr()
        assert code == 2 and err.count("\n") == 1 and f": {key}: " in err and text in err, err
