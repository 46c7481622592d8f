-- Results, as migrations/002_results.sql says; PostgreSQL has no WITHOUT ROWID (its tables are
-- heaps with the primary key as an index either way).
CREATE TABLE results (
  job_id text NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  section text NOT NULL,
  content text NOT NULL,
  PRIMARY KEY (job_id, section)
);
