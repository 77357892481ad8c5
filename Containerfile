# The image behind the README's Kubernetes example: the `mmauv` command on a slim Debian, run
# as an unprivileged user. From a clone of this repository:
#
#   docker build -f Containerfile -t registry.example.org/mmauv:latest .
#   docker run --rm registry.example.org/mmauv:latest mmauv presets
#
# (podman and buildah read the same file.) The build uses the committed Cargo.lock, so the image
# holds exactly the dependency versions the tests ran with.

FROM docker.io/library/rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo install --path crates/mmauv-cli --locked --root /opt/mmauv

FROM docker.io/library/debian:bookworm-slim
COPY --from=build /opt/mmauv/bin/mmauv /usr/local/bin/mmauv
# uid and gid 10001: the Kubernetes example gives its results volume this group (fsGroup).
RUN groupadd --gid 10001 mmauv && useradd --create-home --uid 10001 --gid 10001 mmauv
USER mmauv
WORKDIR /home/mmauv
CMD ["mmauv", "--help"]
