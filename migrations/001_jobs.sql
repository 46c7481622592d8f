-- Jobs: one row per submitted job, written before 201 is sent (docs/SERVICE.md: nothing is
-- lost).
-- seq is the history order (newest first) and the pagination key: AUTOINCREMENT never reuses a
-- value, so a cursor "seq < n" neither repeats nor skips rows while new jobs arrive.
CREATE TABLE jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  status TEXT NOT NULL
    CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  preset TEXT,
  label TEXT NOT NULL DEFAULT '',
  request_json TEXT NOT NULL,      -- the normalised spec, to_json(parse_job_spec(body))
  idempotency_key TEXT,
  body_hash TEXT,                  -- FNV-1a 64 of request_json, compared on a repeated key
  attempt INTEGER NOT NULL DEFAULT 1,
  stage TEXT,
  fraction REAL,
  displacement_mm REAL,
  eta_s REAL,
  created TEXT NOT NULL,           -- RFC 3339 UTC, millisecond precision, fixed width
  started TEXT,
  finished TEXT,
  updated TEXT NOT NULL,
  error_json TEXT,                 -- RFC 9457 problem document when failed
  summary_json TEXT                -- key parameters when succeeded
) STRICT;

CREATE UNIQUE INDEX jobs_idempotency_key ON jobs (idempotency_key)
  WHERE idempotency_key IS NOT NULL;
