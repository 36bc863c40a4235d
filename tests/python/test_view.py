"""lhmp.view: the page of `lhmp view`, written by the same library function (docs/viz.md)."""

import pytest

import lhmp
from conftest import ATC_CLIFF, SOURCE


def _view_or_skip(*args, **kwargs):
    try:
        return lhmp.view(*args, **kwargs)
    except lhmp.IoError as e:
        if "libjs-leaflet" in str(e):
            pytest.skip(f"no Leaflet: {e}")
        raise


def test_view_writes_the_same_page_as_the_cli(tmp_path, cli):
    occ = SOURCE / "data" / "atc" / "map.yaml"
    out = tmp_path / "py.html"
    s = _view_or_skip(lhmp.load_map(ATC_CLIFF), out, occupancy=occ, utc_offset_h=9,
                      title="ATC CLiFF-map")
    cli("view", "--map", ATC_CLIFF, "--occupancy", occ, "--utc-offset-h", 9,
        "--title", "ATC CLiFF-map", "--out", tmp_path / "cli.html")
    page = out.read_bytes()
    assert page == (tmp_path / "cli.html").read_bytes()
    assert s["bytes"] == len(page)
    assert s["frames"] == 1  # one static CLiFF-map
    assert s["cells"] > 1000
    assert b'<script id="lhmp-data"' in page and b"<script src" not in page


def test_view_refuses_predictions_without_their_recordings(tmp_path):
    with pytest.raises(ValueError, match="needs data"):
        lhmp.view(lhmp.load_map(ATC_CLIFF), tmp_path / "v.html", predictions=tmp_path / "r.csv")
