"""Photo sources: the split holds whole packages out, and the reserved packages are never read."""
import pathlib

import pytest

from training.render import sources


def test_sources_split_holds_a_whole_package_out_of_training():
    train, leave = set(sources.SPLIT["train"]), set(sources.SPLIT["leave_out"])
    assert leave and not (train & leave)
    assert set(sources.SOURCES) == train | leave


def test_sources_never_name_the_reserved_evaluation_packages():
    for name, src in sources.SOURCES.items():
        assert name not in sources.RESERVED_PACKAGES
        for reserved in ("mate", "plasma", "/usr/share/wallpapers"):
            assert reserved not in src.root


def test_sources_resolve_gives_disjoint_existing_photos_per_split():
    for kind in ("surfaces", "prints"):
        train = sources.resolve("train", kind)
        leave = sources.resolve("leave_out", kind)
        assert train and leave and not set(train) & set(leave)
        assert all(pathlib.Path(p).is_file() for p in train + leave)
        assert {sources.package_of(p) for p in leave} <= set(sources.SPLIT["leave_out"])


def test_sources_refuse_a_path_inside_a_reserved_package():
    with pytest.raises(PermissionError):
        sources._check_not_reserved("/usr/share/backgrounds/mate/nature/x.jpg")
    with pytest.raises(ValueError):
        sources.resolve("test", "prints")


def test_sources_missing_package_names_the_install(monkeypatch):
    fake = sources.PhotoSource("no-such-package", "/nonexistent/photos", ("*.png",), ("*.png",))
    monkeypatch.setitem(sources.SOURCES, "no-such-package", fake)
    monkeypatch.setitem(sources.SPLIT, "train", ("no-such-package",))
    with pytest.raises(FileNotFoundError, match="apt-get install .*no-such-package"):
        sources.resolve("train", "prints")
