-- Leases, as migrations/005_leases.sql says, in PostgreSQL's dialect. cancel_requested is an
-- integer 0/1 rather than boolean so that one row mapping (server/store_rows.hpp) reads both
-- dialects.
ALTER TABLE jobs ADD COLUMN lease_node text;
ALTER TABLE jobs ADD COLUMN lease_token bigint NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN lease_expires double precision;
ALTER TABLE jobs ADD COLUMN cancel_requested integer NOT NULL DEFAULT 0
  CHECK (cancel_requested IN (0, 1));
CREATE INDEX jobs_leased ON jobs (lease_expires)
  WHERE status IN ('queued', 'running') AND lease_node IS NOT NULL;
