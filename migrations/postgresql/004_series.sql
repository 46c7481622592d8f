-- Series, as migrations/004_series.sql says, in PostgreSQL's dialect (identity seq, no STRICT);
-- the ALTER, the indexes and the series_status view are the same statements.
CREATE TABLE series (
  seq bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,  -- history order and cursor
  id TEXT NOT NULL UNIQUE,
  preset TEXT,
  label TEXT NOT NULL DEFAULT '',
  request_json TEXT NOT NULL,     -- the normalised series spec, to_json(parse_series_spec(body))
  idempotency_key TEXT,           -- its own key space: a job's key and a series' never collide
  body_hash TEXT,                 -- FNV-1a 64 of request_json
  created TEXT COLLATE "C" NOT NULL,          -- RFC 3339 UTC, as jobs.created
  envelope_json TEXT              -- envelope_document() once every job has succeeded
);

CREATE UNIQUE INDEX series_idempotency_key ON series (idempotency_key)
  WHERE idempotency_key IS NOT NULL;
CREATE INDEX series_preset_seq ON series (preset, seq);
CREATE INDEX series_label_seq ON series (label, seq);
CREATE INDEX series_created ON series (created);

ALTER TABLE jobs ADD COLUMN series_id TEXT REFERENCES series (id);
CREATE INDEX jobs_series ON jobs (series_id) WHERE series_id IS NOT NULL;

-- A series' status follows from its jobs' and is not stored (one copy of the truth): failed as
-- soon as one job has failed, else cancelled when one was cancelled, succeeded when all have
-- succeeded, running once one has started, queued before.
CREATE VIEW series_status AS
SELECT s.id AS id,
  CASE
    WHEN EXISTS (SELECT 1 FROM jobs j WHERE j.series_id = s.id AND j.status = 'failed')
      THEN 'failed'
    WHEN EXISTS (SELECT 1 FROM jobs j WHERE j.series_id = s.id AND j.status = 'cancelled')
      THEN 'cancelled'
    WHEN NOT EXISTS (SELECT 1 FROM jobs j WHERE j.series_id = s.id AND j.status <> 'succeeded')
      THEN 'succeeded'
    WHEN EXISTS (SELECT 1 FROM jobs j WHERE j.series_id = s.id AND j.status <> 'queued')
      THEN 'running'
    ELSE 'queued'
  END AS status
FROM series s;
