"""quanta bench sph-throughput: the hand-fused reference does the same work as quanta's passes."""
from __future__ import annotations

from quanta_sph.bench import sph_throughput


def test_throughput_prints_the_hand_fused_reference_beside_quanta():
    lines = list(sph_throughput(n=900, steps=10))  # the reference raises if its numbers differ from quanta's
    text = "\n".join(lines)
    assert "hand-fused reference" in text and "the same numbers to" in text
    for part in ("density pass: quanta", "acceleration pass: quanta", "both passes: quanta"):
        assert part in text
    assert "memory per particle:" in text


def test_start_up_measures_the_example_scenes_and_not_a_calibration_file():
    from quanta.bench.startup import example_scenes

    names = {f"{p.parent.name}/{p.name}" for p in example_scenes()}
    assert "poiseuille/scene.toml" in names and "rock_fracture/brazilian.toml" in names
    assert "rock_fracture/calibrate.toml" not in names
