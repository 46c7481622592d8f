-- Results: one row per served section of a succeeded job (parameters, curves, curves_csv,
-- bands, fields, columns). A section that was not computed has no row. Written in the same
-- transaction that sets the job to succeeded.
CREATE TABLE results (
  job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  section TEXT NOT NULL,
  content TEXT NOT NULL,
  PRIMARY KEY (job_id, section)
) STRICT, WITHOUT ROWID;
