"""pipeline.contracts.liggghts_dump on small dump texts written here (no LIGGGHTS needed)."""

import numpy as np
import pytest

from pipeline.contracts.liggghts_dump import ContractError, iter_dumps, read_dump, read_frames

COLS = "id radius mass x y z vx vy vz omegax omegay omegaz"


def frame(step, rows, n=None, box="ff ff ff", bounds=("-1 1", "-2 2", "0 3"), cols=COLS):
    n = len(rows) if n is None else n
    text = f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS {box}\n"
    text += "\n".join(bounds) + f"\nITEM: ATOMS {cols}\n"
    return text + "".join(r + "\n" for r in rows)


def row(i, z=0.5, vz=-0.1):
    return f"{i} 0.0009 4.7e-06 0.1 0.2 {z} 0 0 {vz} 0 0 0"


def test_reads_columns_box_and_types(tmp_path):
    p = tmp_path / "dump.100.txt"
    p.write_text(frame(100, [row(2, 0.25), row(1, 0.5)]))
    step, box, cols = read_dump(p)
    assert step == 100
    np.testing.assert_array_equal(box, [[-1, 1], [-2, 2], [0, 3]])
    assert cols["id"].dtype == np.int64 and list(cols["id"]) == [2, 1]
    np.testing.assert_allclose(cols["z"], [0.25, 0.5])
    assert set(cols) == set(COLS.split())


def test_multi_frame_file_and_iter_order(tmp_path):
    (tmp_path / "all.txt").write_text(frame(0, [row(1)]) + frame(10, [row(1, 0.4)]))
    assert [f.timestep for f in read_frames(tmp_path / "all.txt")] == [0, 10]
    with pytest.raises(ContractError, match="2 frames"):
        read_dump(tmp_path / "all.txt")
    for s in (2000, 100, 30):  # lexical order differs from numeric order
        (tmp_path / f"d.{s}.txt").write_text(frame(s, [row(1)]))
    assert [f.timestep for f in iter_dumps(tmp_path / "d.*.txt")] == [30, 100, 2000]


def test_zero_atoms_and_triclinic(tmp_path):
    p = tmp_path / "z.txt"
    p.write_text(frame(5, [], box="xy xz yz ff ff ff", bounds=("-1 1 0", "-2 2 0", "0 3 0")))
    _, box, cols = read_dump(p)
    assert cols["x"].shape == (0,) and box[2, 1] == 3


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "empty"),
        (frame(1, [row(1), row(2)], n=3), "truncated"),
        (frame(1, [row(1)], n=2) + frame(2, [row(1)]), "new ITEM"),
        (frame(1, [row(1), "2 0.0009 4.7e-06 0.1 0.2"]), "row has 5 values"),
        (frame(1, [row(1), "2 0.0009 4.7e-06 0.1 0.2 abc 0 0 0 0 0 0"]), "non-numeric"),
        (frame(1, [row(1, z="nan")]), "non-finite"),
        (frame(1, [row(1), row(1)]), "duplicate atom ids"),
        (frame(1, [row(1)], bounds=("-1 1", "2 -2", "0 3")), "lo <= hi"),
        (frame(1, [row(1)], bounds=("-1 1", "-2 2")), "BOX BOUNDS"),
        (frame(1, [row(1)], cols="id x x"), "duplicate column"),
        ("ITEM: TIMESTEP\nabc\n", "integer"),
        ("ITEM: NUMBER OF ATOMS\n1\n", "TIMESTEP"),
        (frame(1, ["1.5 0.0009 4.7e-06 0.1 0.2 0.5 0 0 0 0 0 0"]), "integers"),
    ],
)
def test_malformed_files_raise_contract_error(tmp_path, text, match):
    p = tmp_path / "bad.txt"
    p.write_text(text)
    with pytest.raises(ContractError, match=match):
        read_frames(p)


def test_contract_error_is_value_error_and_missing_pattern(tmp_path):
    assert issubclass(ContractError, ValueError)
    with pytest.raises(ContractError, match="no LIGGGHTS dump"):
        list(iter_dumps(tmp_path / "none.*.txt"))
    (tmp_path / "a.1.txt").write_text(frame(7, [row(1)]))
    (tmp_path / "a.2.txt").write_text(frame(7, [row(1)]))
    with pytest.raises(ContractError, match="repeat or reorder"):
        list(iter_dumps(tmp_path / "a.*.txt"))
