-- Leases (issue 28): the database is the job queue. A worker claims the oldest queued job that
-- no live lease holds; the claim writes its node, raises lease_token (the fencing token: every
-- later write of that worker names node and token, and changes nothing once another claim has
-- raised it) and sets lease_expires, which the worker renews while the engine runs. A lease
-- whose time has passed is reaped by any node: a running job goes back to queued with
-- attempt + 1, a claimed queued one is simply freed. Times are the database's clock in seconds
-- since 1970 (julianday here, clock_timestamp() in PostgreSQL), so nodes' clocks never meet.
-- cancel_requested carries a cancellation to the node that runs the job.
-- lease_node stays after the job ends: the node that ran it.
ALTER TABLE jobs ADD COLUMN lease_node TEXT;
ALTER TABLE jobs ADD COLUMN lease_token INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN lease_expires REAL;
ALTER TABLE jobs ADD COLUMN cancel_requested INTEGER NOT NULL DEFAULT 0
  CHECK (cancel_requested IN (0, 1));
-- The reaper's scan: only unfinished jobs that hold a lease.
CREATE INDEX jobs_leased ON jobs (lease_expires)
  WHERE status IN ('queued', 'running') AND lease_node IS NOT NULL;
