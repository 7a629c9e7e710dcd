"""`hapsuit pair`: key files made once, 0600, atomically; printed for flashing; read back by the core."""

import os
import stat

import pytest

from hapsuit import _core, pairing
from hapsuit.cli import main


@pytest.fixture(autouse=True)
def config_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    return tmp_path


def test_pair_writes_a_private_random_key(config_home, capsys):
    assert main(["pair", "--suit", "lab-1"]) == 0
    path = config_home / "hapsuit" / "suits" / "lab-1.key"
    assert str(path) in capsys.readouterr().out
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    text = path.read_text()
    assert len(text) == 65 and text.endswith("\n") and bytes.fromhex(text)  # 64 hex digits
    assert pairing.load_key("lab-1") == bytes.fromhex(text)
    assert main(["pair", "--suit", "lab-2"]) == 0
    assert pairing.load_key("lab-2") != pairing.load_key("lab-1")
    assert sorted(os.listdir(path.parent)) == ["lab-1.key", "lab-2.key"], "no temporary files left"


def test_an_existing_key_is_kept_unless_forced(capsys):
    assert main(["pair", "--suit", "s"]) == 0
    first = pairing.load_key("s")
    assert main(["pair", "--suit", "s"]) == 1
    assert "already paired" in capsys.readouterr().err
    assert pairing.load_key("s") == first
    assert main(["pair", "--suit", "s", "--force"]) == 0
    assert pairing.load_key("s") != first
    with pytest.raises(pairing.PairingError, match="already there"):
        pairing.write_key(pairing.key_path("s"), first)


def test_show_prints_the_stored_key_for_flashing(capsys):
    assert main(["pair", "--suit", "s", "--show"]) == 0
    out = capsys.readouterr().out
    key = pairing.load_key("s")
    assert f"key (hex): {key.hex()}" in out
    c_line = next(line for line in out.splitlines() if line.startswith("key (C):"))
    assert c_line.count("0x") == 32 and f"0x{key[0]:02x}" in c_line
    assert main(["pair", "--suit", "s", "--show"]) == 0, "--show on a paired suit prints its key"
    assert key.hex() in capsys.readouterr().out
    assert pairing.load_key("s") == key


@pytest.mark.parametrize("name", ["", "../x", "a/b", ".hidden", "x" * 65, "a b"])
def test_bad_suit_names_are_refused(name, capsys):
    assert main(["pair", "--suit", name]) == 1
    assert "bad suit name" in capsys.readouterr().err


def test_a_damaged_key_file_is_reported_with_its_path(config_home):
    path = pairing.key_path("s")
    path.parent.mkdir(parents=True)
    path.write_text("abc\n")
    with pytest.raises(pairing.PairingError, match=r"s\.key: a suit key is 64 hex digits"):
        pairing.load_key("s")
    with pytest.raises(pairing.PairingError, match="pair the suit first"):
        pairing.load_key("other")


def test_the_core_reads_what_pairing_writes():
    key = pairing.new_key()
    pairing.write_key(pairing.key_path("s"), key)
    assert _core.parse_suit_key(pairing.key_path("s").read_text()) == key


@pytest.mark.parametrize("argv", [["run", "--suit", "unpaired"], ["replay", "any.mcap", "--suit", "unpaired"]])
def test_commands_needing_an_unpaired_suit_say_so_in_one_line(argv, capsys):
    assert main(argv) != 0
    err = capsys.readouterr()
    text = " ".join((err.err + err.out).split())  # rich may wrap the line
    assert "unpaired.key: no key (pair the suit first" in text
    assert "Traceback" not in text
