-- Jobs, as migrations/001_jobs.sql says, in PostgreSQL's dialect: seq is an identity column
-- (never reused, as SQLite's AUTOINCREMENT), REAL is double precision (SQLite's REAL is 8 bytes
-- too), the column types are enforced by PostgreSQL itself (SQLite needs STRICT for that), and
-- the RFC 3339 times compare byte by byte (COLLATE "C"), as in SQLite, whatever the database's
-- locale: the history filters compare them as text.
CREATE TABLE jobs (
  seq bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  id text NOT NULL UNIQUE,
  status text NOT NULL
    CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  preset text,
  label text NOT NULL DEFAULT '',
  request_json text NOT NULL,
  idempotency_key text,
  body_hash text,
  attempt bigint NOT NULL DEFAULT 1,
  stage text,
  fraction double precision,
  displacement_mm double precision,
  eta_s double precision,
  created text COLLATE "C" NOT NULL,
  started text COLLATE "C",
  finished text COLLATE "C",
  updated text COLLATE "C" NOT NULL,
  error_json text,
  summary_json text
);

CREATE UNIQUE INDEX jobs_idempotency_key ON jobs (idempotency_key)
  WHERE idempotency_key IS NOT NULL;
