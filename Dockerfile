# shearbox on Debian 12: build with the project's one package list, then run the service.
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
# The job database lives on a volume; SQLite WAL needs a local file system (not NFS/SMB).
VOLUME /var/lib/shearbox
ENTRYPOINT ["/usr/local/bin/shearbox"]
CMD ["help"]
