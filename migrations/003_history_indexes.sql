-- History queries (GET /v1/jobs): newest first by seq, filtered by status, preset, label or a
-- creation-time range. Each filter gets an index ending in seq so the ordered scan stays indexed.
CREATE INDEX jobs_status_seq ON jobs (status, seq);
CREATE INDEX jobs_preset_seq ON jobs (preset, seq);
CREATE INDEX jobs_label_seq ON jobs (label, seq);
CREATE INDEX jobs_created ON jobs (created);
