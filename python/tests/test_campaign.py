"""Campaigns from Python, on a Dask cluster and locally, against `shipland batch`."""

import filecmp

import pytest
from distributed import Client, LocalCluster

import shipland
import shipland.campaign

FILES = ("runs.csv", "aggregate.json", "campaign.json", "dispersion.png")


def same_files(a, b):
    return {f: filecmp.cmp(a / f, b / f, shallow=False) for f in FILES}


def test_a_dask_campaign_is_byte_identical_to_shipland_batch(cli, tmp_path):
    cli("batch", "--preset", "paper", "--runs", 12, "--seed", 9, "--threads", 2, "--out", tmp_path / "cli", "--quiet")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
        # 5 parts of 12 runs: uneven shards, so the merge's ordering is exercised
        agg = shipland.campaign.run(
            shipland.Scenario.preset("paper"), runs=12, seed=9, out_dir=tmp_path / "dask", client=client, parts=5
        )
    assert same_files(tmp_path / "cli", tmp_path / "dask") == {f: True for f in FILES}
    assert agg["runs"] == 12
    assert (tmp_path / "dask" / "manifest.json").is_file() and (tmp_path / "dask" / "scenario.toml").is_file()


def test_a_local_campaign_is_byte_identical_to_shipland_batch(cli, tmp_path):
    cli("batch", "--preset", "paper", "--runs", 6, "--seed", 3, "--threads", 1, "--out", tmp_path / "cli", "--quiet")
    shipland.campaign.run("paper", runs=6, seed=3, out_dir=tmp_path / "here", threads=2)
    assert same_files(tmp_path / "cli", tmp_path / "here") == {f: True for f in FILES}
    # a folder that holds a result is refused, as `shipland batch` refuses it
    with pytest.raises(ValueError, match="not empty"):
        shipland.campaign.run("paper", runs=6, seed=3, out_dir=tmp_path / "here")


def test_a_campaign_refuses_a_python_controller(tmp_path):
    class PD:
        def update(self, inp):
            return [0.0, 0.0, 0.0]

    with pytest.raises(TypeError, match="built-in controller by name"):
        shipland.campaign.run("paper", runs=2, seed=1, out_dir=tmp_path / "x", controller=PD())
