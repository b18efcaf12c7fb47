"""The store on each backend (SQLite, and a private PostgreSQL): exact round trips, "already there",
first parent kept, `created` strictly increasing under concurrent writers and a clock stepped back;
and on PostgreSQL the schema moved only by `ndfshade db upgrade`, one-line CLI errors, and a full disk
refused whole as `StoreFull`."""

from __future__ import annotations

import base64
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.imageio import encode_png8
from ndfshade_core.material import DATA_URI_PREFIX, parse_material
from ndfshade_server.store import Store, StoreFull, StoreUnavailable
from ndfshade_server.store.postgres import MIGRATIONS as PG_MIGRATIONS

from .conftest import material_json, small_tmpfs

WRITERS = 4
WRITES = 15


@pytest.fixture
def store(store_env, tmp_path: Path):
    opened = Store(tmp_path, store_env(tmp_path).get("NDFSHADE_DATABASE_URL", ""))
    yield opened
    opened.close()


def put(store: Store, name: str, preset: str = "beckmann", parent: str | None = None) -> str:
    document = material_json(preset, name=name)
    material_id = parse_material(document).content_id()
    store.put_material(material_id, document, parent)
    return material_id


def test_round_trip_is_exact_and_a_second_write_is_already_there(store: Store) -> None:
    document = material_json("velvet", name="round trip", kd=(0.1, 0.2, 0.3))
    material_id = parse_material(document).content_id()
    assert store.put_material(material_id, document) is True
    assert store.put_material(material_id, document) is False
    assert store.material_json(material_id) == document
    assert store.has_material(material_id) and not store.has_material("0" * 32)
    assert store.material_json("0" * 32) is None and store.material_info("0" * 32) is None
    same_image = material_json("velvet", name="other name")  # same NDF bytes: one blob
    store.put_material(parse_material(same_image).content_id(), same_image)
    assert store.counts() == {"materials": 2, "meshes": 0, "environments": 0, "blobs": 1}
    assert store.material_info(material_id)["name"] == "round trip"


def test_the_first_parent_is_kept(store: Store) -> None:
    original, other = put(store, "original"), put(store, "other", "star")
    remix = put(store, "remix", "silk", parent=original)
    assert put(store, "remix", "silk", parent=other) == remix
    assert store.material_info(remix)["parent"] == original
    assert store.remix_counts([original, other]) == {original: 1}
    page = store.materials_page(None, 10, parent=original)
    assert [(m["id"], m["parent_name"]) for m in page] == [(remix, "original")]


def test_meshes_round_trip_byte_identical(store: Store) -> None:
    data = os.urandom(3 * 1024 * 1024 // 2)  # more than one SQLite blob slice
    assert store.put_mesh("a" * 64, "obj", data) is True
    assert store.put_mesh("a" * 64, "obj", b"other") is False
    assert store.mesh("a" * 64) == ("obj", data) and store.has_mesh("a" * 64) and store.mesh("b" * 64) is None


def test_environments_round_trip_byte_identical(store: Store) -> None:
    data = os.urandom(4096)
    info = {"format": "hdr", "width": 64, "height": 32}
    assert store.put_environment("e" * 32, info, data) is True
    assert store.put_environment("e" * 32, info, b"other") is False
    assert store.environment("e" * 32) == data and store.environment("f" * 32) is None
    assert store.environment_info("e" * 32) == {"id": "e" * 32, **info, "bytes": len(data)}
    assert store.has_environment("e" * 32) and not store.has_environment("f" * 32)
    assert store.counts()["environments"] == 1


def test_created_is_strictly_increasing_across_concurrent_writers(store: Store) -> None:
    order: dict[str, list[str]] = {}

    def write(writer: int) -> None:
        order[writer] = [
            put(store, f"w{writer} #{n}", ("ggx", "velvet", "star", "silk")[writer]) for n in range(WRITES)
        ]

    threads = [threading.Thread(target=write, args=(n,)) for n in range(WRITERS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    listed = store.materials_page(None, WRITERS * WRITES + 1)
    assert len(listed) == WRITERS * WRITES
    created = {m["id"]: m["created"] for m in listed}
    assert len(set(created.values())) == len(created)
    for ids in order.values():  # each writer's own writes sort in the order it made them
        assert [created[i] for i in ids] == sorted(created[i] for i in ids)
    newest = store.newest_key()
    assert newest == (listed[0]["created"], listed[0]["id"])
    half = store.materials_page((listed[29]["created"], listed[29]["id"]), 100)
    assert [m["id"] for m in half] == [m["id"] for m in listed[30:]]


def test_a_write_committed_later_sorts_newer(store: Store) -> None:
    """A writer that computes its `created` while another's transaction is open must not commit a key
    older than the one the other commits later (a gallery reader between the two commits would page
    past it): writers are serialised, so the second waits and sorts newer."""
    other = material_json("star", name="committed second")
    other_id = parse_material(other).content_id()
    writer = threading.Thread(target=store.put_material, args=(other_id, other))
    with store.db.write() as db:
        db.execute(
            "INSERT INTO materials (id, document, created, parent) VALUES (?, '{}', ?, NULL)",
            ("a" * 32, time.time() - 3600),
        )  # an open write with an older clock
        writer.start()
        writer.join(timeout=3)  # bounded: a serialised writer is still waiting for the lock here
        finished_first = not writer.is_alive()
    writer.join()
    created = {m["id"]: m["created"] for m in store.materials_page(None, 10)}
    assert not finished_first, "a second writer committed while another write transaction was open"
    assert created[other_id] > created["a" * 32]


def test_a_new_material_sorts_first_even_when_the_clock_stepped_back(store: Store) -> None:
    first = put(store, "written before the step")
    with store.db.write() as db:
        db.execute("UPDATE materials SET created = ?", (time.time() + 3600,))  # as if the clock went back an hour
    second = put(store, "written after the step", "star")
    newest, older = store.materials_page(None, 2)
    assert (newest["id"], older["id"]) == (second, first) and newest["created"] > older["created"]


def db_cli(url: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ndfshade_core.cli", *args],
        capture_output=True,
        text=True,
        env={**os.environ, "NDFSHADE_DATABASE_URL": url},
        timeout=60,
    )


def test_postgres_schema_moves_only_with_db_upgrade(postgres, tmp_path: Path) -> None:
    url = postgres.database("upgrade_cli", upgrade=False)
    with pytest.raises(StoreUnavailable, match="run `ndfshade db upgrade`"):
        Store(tmp_path, url)
    done = db_cli(url, "db", "upgrade")
    assert done.returncode == 0 and f"0 -> {len(PG_MIGRATIONS)}" in done.stdout, done.stderr
    again = db_cli(url, "db", "upgrade")
    assert again.returncode == 0 and f"{len(PG_MIGRATIONS)} -> {len(PG_MIGRATIONS)}" in again.stdout
    store = Store(tmp_path, url)
    assert store.counts() == {"materials": 0, "meshes": 0, "environments": 0, "blobs": 0}
    with store.db.write() as db:
        db.execute("UPDATE ndfshade_schema SET version = ?", (len(PG_MIGRATIONS) + 1,))
    store.close()
    with pytest.raises(StoreUnavailable, match="newer than this ndfshade"):
        Store(tmp_path, url)
    newer = db_cli(url, "db", "upgrade")
    assert newer.returncode != 0 and "newer than this ndfshade" in newer.stderr


@pytest.mark.parametrize("url", ["postgresql://ndfshade@127.0.0.1:1/none", "postgresql://%zz@/", "mysql://x/y"])
@pytest.mark.parametrize("command", [("db", "upgrade"), ("serve", "--port", "0")])
def test_a_bad_or_unreachable_database_is_a_one_line_cli_error(
    url: str, command: tuple[str, ...], tmp_path: Path
) -> None:
    done = db_cli(url, *command, "--data", str(tmp_path))
    assert done.returncode != 0
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ndfshade {command[0]}: error:"), done.stderr


def test_a_full_disk_on_postgres_is_store_full_and_nothing_is_stored(postgres, tmp_path: Path) -> None:
    """The database's tables on a 16 MiB tmpfs (a tablespace; the WAL stays on the big disk, where running
    out would stop PostgreSQL rather than fail one write): a write that cannot extend a table is
    `StoreFull`, rolled back whole, and the same write succeeds once there is room."""
    with small_tmpfs(postgres.directory / "small") as mount_point:  # where the server's user can reach it
        try:
            url = postgres.database_on_disk("disk_full", mount_point)
            store = Store(tmp_path, url)
            filler = mount_point / "filler"
            with open(filler, "wb") as stream:  # leave less room than the material's image needs
                while shutil.disk_usage(mount_point).free > 256 * 1024:
                    stream.write(b"\0" * 64 * 1024)
            document = {
                **material_json(name="too big"),
                "diffuse_texture": DATA_URI_PREFIX
                + base64.b64encode(
                    encode_png8(np.random.default_rng(1).integers(0, 256, (600, 600, 3), dtype=np.uint8))
                ).decode(),
            }  # ≈ 1 MiB of noise
            with pytest.raises(StoreFull):
                store.put_material("c" * 32, document)
            assert store.counts() == {
                "materials": 0,
                "meshes": 0,
                "environments": 0,
                "blobs": 0,
            } and not store.has_material("c" * 32)
            filler.unlink()
            assert store.put_material("c" * 32, document) is True
            assert store.material_json("c" * 32) == document
            store.close()
        finally:
            postgres.drop("disk_full")
