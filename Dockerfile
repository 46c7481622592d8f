# shearbox on Debian 12: build with the project's one package list (its "build" lines), then a
# runtime image with only its "runtime" lines (the shared libraries the binary loads), running
# the service (shearbox serve) on 0.0.0.0:8080 as the unprivileged user shearbox (uid 10001),
# its SQLite database on a volume.
#   docker build -t shearbox .
#   docker run -p 127.0.0.1:8080:8080 -v shearbox-data:/var/lib/shearbox shearbox
# With buildah, keep the HEALTHCHECK (the OCI image format has none): buildah bud --format docker.
# The same flags as on the command line can follow the image name (docker run ... shearbox serve
# --workers 4), or be given as environment variables (-e SHEARBOX_TOKEN=...). Checked from a bare
# Debian 12 by scripts/check-fresh (scripts/fresh-image).
FROM debian:12 AS build
COPY scripts/packages scripts/debian-packages.txt /tmp/packages/
RUN apt-get update -qq \
 && /tmp/packages/packages build | xargs apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DSHEARBOX_BUILD_TESTS=OFF -DSHEARBOX_BUILD_BENCH=OFF \
 && cmake --build /build -j2 --target shearbox

FROM debian:12
COPY scripts/packages scripts/debian-packages.txt /tmp/packages/
RUN apt-get update -qq \
 && /tmp/packages/packages runtime | xargs apt-get install -y -qq --no-install-recommends \
 && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /tmp/packages
# apt-get clean and the *.bin caches: Docker Hub's debian:12 drops them by an apt hook, a plain
# Debian 12 root (debootstrap) keeps them, 70 MB in this layer.
# The server runs unprivileged and owns only its data folder. A named volume takes this owner on
# first use; a host folder mounted there must be writable by uid 10001.
RUN useradd --system --uid 10001 --user-group --no-create-home --home-dir /var/lib/shearbox \
            --shell /usr/sbin/nologin shearbox \
 && mkdir -p /var/lib/shearbox && chown shearbox:shearbox /var/lib/shearbox
COPY --from=build /build/shearbox /usr/local/bin/shearbox
COPY scripts/container-health /usr/local/bin/shearbox-health
# The job database lives on a volume; SQLite WAL needs a local file system (not NFS/SMB), so
# mount a Docker volume or a local directory, never a network share.
VOLUME /var/lib/shearbox
WORKDIR /var/lib/shearbox
# Numeric, so that a runtime can check it is not root without reading /etc/passwd.
USER 10001:10001
# Inside the container the server must listen on every interface to be reachable through the
# published port; publish it on the host's loopback unless it should be public (and then set
# SHEARBOX_TOKEN). Set the port with SHEARBOX_PORT rather than --port: the health check reads it.
ENV SHEARBOX_HOST=0.0.0.0 \
    SHEARBOX_PORT=8080 \
    SHEARBOX_DB=/var/lib/shearbox/shearbox.db
EXPOSE 8080
# GET /v1/health through bash's /dev/tcp (no curl in the image): healthy on 200, i.e. database
# reachable and every worker alive; it sends SHEARBOX_TOKEN when set.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 CMD ["/usr/local/bin/shearbox-health"]
# shearbox takes SIGTERM itself (sigwait), also as PID 1: `docker stop` is a graceful stop and
# running jobs go back to the queue for the next start.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/shearbox"]
CMD ["serve"]
