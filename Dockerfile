# shearbox on Debian 12: build with the project's one package list, then run the service
# (shearbox serve) on 0.0.0.0:8080 with its SQLite database on a volume.
#   docker build -t shearbox .
#   docker run -p 127.0.0.1:8080:8080 -v shearbox-data:/var/lib/shearbox shearbox
# The same flags as on the command line can follow the image name (docker run ... shearbox serve
# --workers 4), or be given as environment variables (-e SHEARBOX_TOKEN=...).
FROM debian:12 AS build
COPY scripts/debian-packages.txt /tmp/debian-packages.txt
RUN apt-get update -qq \
 && grep -vE '^\s*(#|$)' /tmp/debian-packages.txt | xargs apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DSHEARBOX_BUILD_TESTS=OFF -DSHEARBOX_BUILD_BENCH=OFF \
 && cmake --build /build -j2

FROM debian:12
COPY scripts/debian-packages.txt /tmp/debian-packages.txt
# The runtime needs the shared libraries of the same list (cpp-httplib, sqlite, spdlog); the -dev
# packages pull them in, which keeps the list in one place.
RUN apt-get update -qq \
 && grep -vE '^\s*(#|$)' /tmp/debian-packages.txt | grep -vE '^(cmake|g\+\+|pkg-config)$' \
    | xargs apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/shearbox /usr/local/bin/shearbox
# The job database lives on a volume; SQLite WAL needs a local file system (not NFS/SMB), so
# mount a Docker volume or a local directory, never a network share.
RUN mkdir -p /var/lib/shearbox
VOLUME /var/lib/shearbox
# Inside the container the server must listen on every interface to be reachable through the
# published port; publish it on the host's loopback unless it should be public (and then set
# SHEARBOX_TOKEN).
ENV SHEARBOX_HOST=0.0.0.0 \
    SHEARBOX_PORT=8080 \
    SHEARBOX_DB=/var/lib/shearbox/shearbox.db
EXPOSE 8080
# shearbox takes SIGTERM itself (sigwait), also as PID 1: `docker stop` is a graceful stop and
# running jobs go back to the queue for the next start.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/shearbox"]
CMD ["serve"]
