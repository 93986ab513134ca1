"""Image files through OpenImageIO."""
import numpy as np
import pytest

from defocusmatte import io


@pytest.mark.parametrize("name, bits, tol", [("a.png", 16, 1 / 65535), ("a.tif", 16, 1 / 65535),
                                              ("a.exr", 32, 1e-7), ("a.png", 8, 0.02)])
def test_round_trip(tmp_path, rng, name, bits, tol):
    x = rng.random((13, 17, 3)).astype(np.float32)
    path = tmp_path / name
    io.write_image(path, x, bits=bits)
    y = io.read_image(path)
    assert y.dtype == np.float32 and y.shape == x.shape
    np.testing.assert_allclose(y, x, atol=tol)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp")]


def test_eight_bit_is_srgb_by_default(tmp_path):
    grey = np.full((4, 4, 3), 0.5, np.float32)
    io.write_image(tmp_path / "g.png", grey, bits=8)
    import cv2
    stored = cv2.imread(str(tmp_path / "g.png"), cv2.IMREAD_UNCHANGED)
    assert abs(int(stored[0, 0, 0]) - 188) <= 1  # sRGB(0.5) = 0.7354 -> 188
    linear = io.read_image(tmp_path / "g.png", encoding="linear")
    assert abs(float(linear[0, 0, 0]) - 188 / 255) < 1e-6
    assert abs(float(io.read_image(tmp_path / "g.png")[0, 0, 0]) - 0.5) < 0.005


def test_sixteen_bit_is_linear_by_default(tmp_path):
    import cv2
    v = np.array([[[1000, 30000, 65535]]], np.uint16)
    cv2.imwrite(str(tmp_path / "v.png"), v)
    x = io.read_image(tmp_path / "v.png")
    np.testing.assert_allclose(x[0, 0], v[0, 0, ::-1] / 65535.0, atol=1e-7)  # cv2 writes BGR


def test_grey_and_rgb_helpers(tmp_path, rng):
    g = rng.random((5, 6)).astype(np.float32)
    io.write_image(tmp_path / "g.png", g)
    assert io.read_image(tmp_path / "g.png").shape == (5, 6, 1)
    assert io.read_rgb(tmp_path / "g.png").shape == (5, 6, 3)
    np.testing.assert_allclose(io.read_grey(tmp_path / "g.png"), g, atol=1e-4)


def test_errors_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        io.read_image(tmp_path / "missing.png")
    (tmp_path / "junk.png").write_bytes(b"not an image")
    with pytest.raises(ValueError):
        io.read_image(tmp_path / "junk.png")
    with pytest.raises(ValueError, match="non-finite"):
        io.write_image(tmp_path / "n.png", np.full((2, 2), np.nan, np.float32))
    with pytest.raises(ValueError):
        io.write_image(tmp_path / "no_such_dir" / "x.png", np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError, match="encoding"):
        io.read_image(tmp_path / "x.png", encoding="gamma")


def test_linear_to_srgb8_rounds_the_srgb_encoding_and_clips():
    from defocusmatte.io import linear_to_srgb, linear_to_srgb8

    v = np.array([-0.5, 0.0, 0.001, 0.0031308, 0.18, 0.5, 1.0, 2.0], np.float32)
    out = linear_to_srgb8(v)
    assert out.dtype == np.uint8
    np.testing.assert_array_equal(out, np.rint(linear_to_srgb(v).astype(np.float64) * 255.0).astype(np.uint8))
    assert out[0] == 0 and out[-1] == 255 and out[4] == 118  # 18 % grey is sRGB 118


def test_srgb_transfer_functions_invert_each_other_and_keep_float64():
    from defocusmatte.io import linear_to_srgb, srgb8_to_linear, srgb_to_linear
    # the standard's own pair of break points, and mid-grey
    np.testing.assert_allclose(linear_to_srgb(np.array([0.0, 0.0031308, 0.18, 1.0])),
                               [0.0, 0.04045, 0.46135612, 1.0], atol=1e-6)
    values = np.linspace(0.0, 1.0, 101)
    assert linear_to_srgb(values).dtype == np.float64 and linear_to_srgb(values.astype(np.float32)).dtype == np.float32
    np.testing.assert_allclose(srgb_to_linear(linear_to_srgb(values)), values, atol=1e-12)
    np.testing.assert_allclose(linear_to_srgb(np.array([-0.5, 2.0])), [0.0, 1.0], atol=1e-12)  # clipped
    codes = np.arange(256)
    np.testing.assert_allclose(srgb8_to_linear(codes), srgb_to_linear(codes / 255.0), rtol=1e-6, atol=1e-9)


def test_the_core_stub_names_everything_the_extension_exports():
    # python/defocusmatte/_core.pyi is generated from the bindings; a binding added or renamed
    # without regenerating it fails here
    import ast
    from pathlib import Path

    from defocusmatte import _core
    stub = Path(_core.__file__).with_name("_core.pyi")
    if not stub.exists():  # an installed wheel without the source tree's stub
        stub = Path(__file__).resolve().parents[1] / "python" / "defocusmatte" / "_core.pyi"
    tree = ast.parse(stub.read_text())
    declared = {node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
    declared |= {t.id for node in tree.body if isinstance(node, (ast.Assign, ast.AnnAssign))
                 for t in ([node.target] if isinstance(node, ast.AnnAssign) else node.targets)
                 if isinstance(t, ast.Name)}
    public = {name for name in dir(_core) if not name.startswith("_")}
    assert public <= declared, sorted(public - declared)
    solve_options_fields = {name for name, value in vars(_core.SolveOptions).items() if isinstance(value, property)}
    stubbed = next(node for node in tree.body if isinstance(node, ast.ClassDef) and node.name == "SolveOptions")
    stubbed_fields = {node.name for node in stubbed.body if isinstance(node, ast.FunctionDef)}
    stubbed_fields |= {node.target.id for node in stubbed.body if isinstance(node, ast.AnnAssign)}
    assert solve_options_fields <= stubbed_fields, sorted(solve_options_fields - stubbed_fields)


def test_every_option_field_is_documented_with_its_default_from_the_header():
    # the docstrings come from cpp/solver/options.h's comments through scripts/gen_option_docs.py; a field
    # added without a comment, or the header edited without regenerating cpp/bindings/option_docs.h, fails
    import subprocess
    import sys
    from pathlib import Path

    from defocusmatte import _core
    root = Path(__file__).resolve().parents[1]
    check = subprocess.run([sys.executable, str(root / "scripts" / "gen_option_docs.py"), "--check"],
                           capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    for cls in (_core.SolveOptions, _core.RegularizationWeights):
        fields = {name: value for name, value in vars(cls).items() if isinstance(value, property)}
        assert len(fields) >= 9
        for name, prop in fields.items():
            doc = (prop.__doc__ or "").strip()
            assert doc and doc != name, f"{cls.__name__}.{name} has no docstring"
            assert name in ("log", "regularization") or "(default: " in doc, f"{cls.__name__}.{name}: {doc}"
    assert "(default: 0.001)" in _core.RegularizationWeights.alpha_coherence.__doc__
