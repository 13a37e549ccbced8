"""graspsim trial --rrd: the trial read back from the rerun file."""

import numpy as np
from rerun.chunk import RrdReader

from graspsim.cli import main


def test_trial_rrd_shows_the_lift_and_the_result(tmp_path, capsys):
    path = tmp_path / "trial.rrd"
    assert main(["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                 "--rrd", str(path)]) == 0
    assert "SUCCESS" in capsys.readouterr().out
    cols: dict[str, list] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        cols.setdefault(chunk.entity_path.lstrip("/"), []).append(chunk.to_record_batch())

    def values(entity, column):
        return [v for b in cols[entity] if column in b.schema.names
                for cell in b.column(column).to_pylist() if cell for v in cell]

    z = np.array(values("world/bh3/object", "Transform3D:translation")).reshape(-1, 3)[:, 2]
    assert len(z) > 25
    assert z.max() - z[0] > 0.08  # lifted by about 10 cm
    assert values("results/bh3/success", "Scalars:scalars") == [1.0]
    assert any(e.startswith("world/bh3/links/") for e in cols)
    assert "world/bh3/contacts" in cols
