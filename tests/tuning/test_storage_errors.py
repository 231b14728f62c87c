"""Storage errors classified by the driver's code (issue 25 item 5), produced for real:
PostgreSQL's SQLSTATE (psycopg ``sqlstate``) and SQLite's result code (``sqlite_errorcode``)
decide whether :func:`storage.with_retries` retries; message substrings only where the
driver gives no code (PostgreSQL refusing the connection itself: libpq has no SQLSTATE
before a session exists)."""

from __future__ import annotations

import sqlite3
import threading
import uuid

import pytest
import sqlalchemy as sa
from conftest import PG_URL
from sqlalchemy.exc import DBAPIError

from ehfls_tune.tuning.store import storage
from ehfls_tune.tuning.store.storage import (
    StorageError,
    StorageLost,
    classify,
    is_creation_race,
    with_retries,
)


def failure(url: str, sql: str = "SELECT 1", connect_args: dict | None = None, setup=None) -> DBAPIError:
    """The SQLAlchemy error ``sql`` raises on ``url`` (fails the test if none)."""
    engine = sa.create_engine(url, connect_args=connect_args or {})
    try:
        with engine.connect() as c:
            if setup:
                setup(c)
            c.execute(sa.text(sql))
    except DBAPIError as exc:
        return exc
    finally:
        engine.dispose()
    pytest.fail(f"{sql!r} on {url} did not fail")


# ---------------------------------------------------------------- SQLite


def test_sqlite_errors_are_classified_by_their_result_code(tmp_path):
    db = tmp_path / "ok.db"
    sqlite3.connect(db).execute("CREATE TABLE t (x PRIMARY KEY)").connection.commit()
    notdb = tmp_path / "notdb.db"
    notdb.write_text("not a database " * 200)
    cases = {
        "missing folder": (failure(f"sqlite:///{tmp_path}/nofolder/x.db"), True, "SQLITE_CANTOPEN (14)"),
        "not a database": (
            failure(f"sqlite:///{notdb}", "SELECT * FROM sqlite_master"),
            True,
            "SQLITE_NOTADB (26)",
        ),
        "no such table": (failure(f"sqlite:///{db}", "SELECT * FROM nosuch"), True, "SQLITE_ERROR (1)"),
        # read-only file: the URI mode (chmod does not stop root, who runs CI)
        "read-only": (
            failure(f"sqlite:///file:{db}?mode=ro&uri=true", "INSERT INTO t VALUES (1)"),
            True,
            "SQLITE_READONLY (8)",
        ),
        "duplicate row": (
            failure(
                f"sqlite:///{db}",
                "INSERT INTO t VALUES (2)",
                setup=lambda c: c.execute(sa.text("INSERT INTO t VALUES (2)")),
            ),
            False,
            "SQLITE_CONSTRAINT_PRIMARYKEY (1555)",
        ),
    }
    holder = sqlite3.connect(db)
    holder.execute("BEGIN EXCLUSIVE")  # another writer holds the database
    try:
        cases["locked"] = (
            failure(f"sqlite:///{db}", "INSERT INTO t VALUES (3)", connect_args={"timeout": 0.05}),
            False,
            "SQLITE_BUSY (5)",
        )
    finally:
        holder.rollback()
        holder.close()
    got = {name: classify(exc) for name, (exc, _, _) in cases.items()}
    want = {name: (permanent, grounds) for name, (_, permanent, grounds) in cases.items()}
    assert got == want


def test_a_permanent_sqlite_error_is_not_retried_and_a_locked_database_is(tmp_path):
    db = tmp_path / "ok.db"
    sqlite3.connect(db).execute("CREATE TABLE t (x)").connection.commit()
    engine = sa.create_engine(f"sqlite:///{db}", connect_args={"timeout": 0.01})
    calls = []

    def missing_table():
        calls.append(1)
        with engine.connect() as c:
            c.execute(sa.text("SELECT * FROM nosuch"))

    with pytest.raises(StorageLost, match="no such table: nosuch — not retried"):
        with_retries(missing_table, "read", retries=3, first_wait_s=0)
    assert len(calls) == 1

    holder = sqlite3.connect(db)
    holder.execute("BEGIN EXCLUSIVE")
    calls.clear()

    def insert():
        calls.append(1)
        if len(calls) == 3:  # the other writer is done after the second try
            holder.rollback()
        with engine.begin() as c:
            c.execute(sa.text("INSERT INTO t VALUES (1)"))
        return "written"

    try:
        assert with_retries(insert, "write", retries=3, first_wait_s=0) == "written"
    finally:
        holder.close()
        engine.dispose()
    assert len(calls) == 3


def test_a_sqlite_creation_race_is_told_from_a_permanent_error(tmp_path):
    db = tmp_path / "ok.db"
    sqlite3.connect(db).execute("CREATE TABLE t (x PRIMARY KEY)").connection.commit()
    exists = failure(f"sqlite:///{db}", "CREATE TABLE t (x)")  # SQLITE_ERROR: only the message says
    assert is_creation_race(exists) and classify(exists) == (True, "SQLITE_ERROR (1)")
    assert not is_creation_race(failure(f"sqlite:///{db}", "SELECT * FROM nosuch"))


def test_make_storage_names_an_unopenable_sqlite_file(tmp_path):
    notdb = tmp_path / "study.db"
    notdb.write_text("not a database " * 200)
    with pytest.raises(StorageError, match=r"cannot open the study storage .*file is not a database"):
        storage.make_storage(f"sqlite:///{notdb}")


# ---------------------------------------------------------------- PostgreSQL


def pg(url: str = PG_URL) -> str:
    return url.replace("postgresql://", "postgresql+psycopg://", 1)


@pytest.mark.postgres
def test_postgres_errors_are_classified_by_their_sqlstate():
    table = f"ehfls_lock_{uuid.uuid4().hex[:8]}"
    engine = sa.create_engine(pg())
    with engine.begin() as c:
        c.execute(sa.text(f"CREATE TABLE {table} (x int)"))
    try:
        held = threading.Event()
        release = threading.Event()

        def hold_lock():
            with engine.begin() as c:
                c.execute(sa.text(f"LOCK TABLE {table} IN ACCESS EXCLUSIVE MODE"))
                held.set()
                release.wait(30)

        holder = threading.Thread(target=hold_lock)
        holder.start()
        assert held.wait(30)
        try:
            locked = failure(pg(), f"SELECT * FROM {table}", connect_args={"options": "-c lock_timeout=50"})
        finally:
            release.set()
            holder.join()
        duplicate = failure(pg(), f"CREATE TABLE {table} (x int)")
        undefined = failure(pg(), "SELECT * FROM ehfls_no_such_table")
        assert is_creation_race(duplicate) and not is_creation_race(undefined)
        got = {
            "undefined table": classify(undefined),
            "syntax error": classify(failure(pg(), "SELEC 1")),
            "duplicate table": classify(duplicate),
            "statement timeout": classify(
                failure(pg(), "SELECT pg_sleep(5)", connect_args={"options": "-c statement_timeout=50"})
            ),
            "lock not available": classify(locked),
        }
    finally:
        with engine.begin() as c:
            c.execute(sa.text(f"DROP TABLE IF EXISTS {table}"))
        engine.dispose()
    assert got == {
        "undefined table": (True, "SQLSTATE 42P01"),
        "syntax error": (True, "SQLSTATE 42601"),
        "duplicate table": (True, "SQLSTATE 42P07"),
        "statement timeout": (False, "SQLSTATE 57014"),
        "lock not available": (False, "SQLSTATE 55P03"),
    }


@pytest.mark.postgres
def test_postgres_connection_refusals_fall_back_to_the_message():
    """libpq gives no SQLSTATE for a refused connection: the documented substrings decide."""
    base = sa.engine.make_url(pg())
    got = {
        "unknown database": classify(failure(base.set(database="ehfls_no_such_db").render_as_string(False))),
        "unknown role": classify(failure(base.set(username="ehfls_no_such_role").render_as_string(False))),
        "nothing listening": classify(
            failure(base.set(port=1).render_as_string(False), connect_args={"connect_timeout": 5})
        ),
    }
    assert got == {
        "unknown database": (True, "message 'does not exist'"),
        "unknown role": (True, "message 'does not exist'"),
        "nothing listening": (False, "message (no code, no known cause)"),
    }


@pytest.mark.postgres
def test_an_unknown_postgres_database_is_reported_at_once():
    url = sa.engine.make_url(PG_URL).set(database="ehfls_no_such_db").render_as_string(False)
    with pytest.raises(
        StorageError, match=r'cannot open the study storage .*database "ehfls_no_such_db" does not exist'
    ):
        storage.make_storage(url)
