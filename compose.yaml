# Two shearbox nodes on one PostgreSQL database (README, "Several nodes on one PostgreSQL";
# docs/SERVICE.md, "Many nodes"). Either node answers for every job; each runs its own workers.
#   POSTGRES_PASSWORD=... SHEARBOX_TOKEN=... docker compose up --build
#   curl -H "Authorization: Bearer $SHEARBOX_TOKEN" http://127.0.0.1:8081/v1/health
# Both secrets come from the environment (or an .env file beside this one, kept out of git);
# nothing secret is committed here. The password goes into a URL: use URL-safe characters.
name: shearbox

# The one definition of a node, merged into node1 and node2 below.
x-node: &node
  build: .
  # A node that comes back under the same SHEARBOX_NODE takes its jobs back at once instead of
  # leaving them to wait for their leases to expire.
  restart: unless-stopped
  depends_on:
    postgres:
      condition: service_healthy
  # SIGTERM puts running jobs back in the queue (they stop within 64 engine steps) for another
  # node to take; 30 s rather than Docker's 10 s leaves room for that when the database is slow.
  stop_grace_period: 30s

# Without SHEARBOX_NODE, which each node adds for itself: a shared name would let one node's
# restart take the other's jobs.
x-node-env: &node-env
  SHEARBOX_DB: postgresql://shearbox:${POSTGRES_PASSWORD}@postgres:5432/shearbox
  # Required: inside the network the server listens on 0.0.0.0 (the image's SHEARBOX_HOST), and
  # every node must have the same token because any node answers for any job.
  SHEARBOX_TOKEN: ${SHEARBOX_TOKEN:?set SHEARBOX_TOKEN, the same bearer token for every node}
  # On one host the nodes share its cores; SHEARBOX_CORES or SHEARBOX_WORKERS split them.

services:
  # postgres:15 is what a user would pull; the project's own checks build only from Debian
  # packages and test with Debian 12's PostgreSQL 15 (scripts/pg-test-cluster). The schema
  # needs PostgreSQL 10 or later (identity columns); only 15 is tested.
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: shearbox
      POSTGRES_DB: shearbox
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
    volumes:
      - pgdata:/var/lib/postgresql/data
    # Not published: only the nodes, on this network, reach it.
    healthcheck:
      # Over TCP: the image's first-run initialisation server listens on its socket only, so
      # this stays unhealthy until the real server is up.
      test: ["CMD", "pg_isready", "-h", "127.0.0.1", "-U", "shearbox", "-d", "shearbox"]
      interval: 5s
      timeout: 5s
      retries: 12
      start_period: 30s

  # More nodes: copy node2 as nodeN with its own SHEARBOX_NODE, host port and volume. For
  # `docker compose up --scale`, use a service like these without SHEARBOX_NODE (each replica
  # then names itself HOST-PID, and every container's hostname differs) and with ports
  # "127.0.0.1::8080" (a free host port each; `docker compose port --index N SERVICE 8080`).
  node1:
    <<: *node
    environment:
      <<: *node-env
      SHEARBOX_NODE: node1
    # Loopback only: a reverse proxy or an SSH tunnel is the way in from elsewhere.
    ports:
      - "127.0.0.1:8081:8080"
    # No SQLite file here; the volume keeps this node's specimen cache (./shearbox.specimens in
    # the working folder /var/lib/shearbox) across restarts, so a job that differs from an
    # earlier one only in shearing skips generation and consolidation. One volume per node:
    # the cache's temporary file names hold the PID, 1 in every container, so nodes must not
    # share a folder.
    volumes:
      - node1-data:/var/lib/shearbox

  node2:
    <<: *node
    environment:
      <<: *node-env
      SHEARBOX_NODE: node2
    ports:
      - "127.0.0.1:8082:8080"
    volumes:
      - node2-data:/var/lib/shearbox

volumes:
  pgdata:
  node1-data:
  node2-data:
