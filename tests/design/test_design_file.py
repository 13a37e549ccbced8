from graspsim.assets import data_dir, design_file


def test_a_bare_name_is_the_shipped_design_spec():
    assert design_file("bh3_links") == (data_dir("designs") / "bh3_links.yaml").resolve()
    assert design_file("sah_synergies").parent.name == "designs"  # not experiments/ of that name
