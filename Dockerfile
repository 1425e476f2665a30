# tracksim in a container, for the batch engines (docs/sweeps.md: Slurm with Apptainer/Singularity
# or Docker, a Kubernetes Indexed Job with deploy/k8s/sweep-job.yaml).
#
#   docker build -t tracksim .
#   docker run --rm -v "$PWD/out:/out" tracksim sweep /opt/tracksim/scenes/sweeps/paper-design.sweep.toml --out /out/paper-design
#
# Two stages: the build (the Rust toolchain, the release binary; .cargo/config.toml builds for
# x86-64-v3, so the nodes need AVX2 and FMA) and the run (Debian slim with the binary and the
# shipped scenes). CI does not build the image (a release build of rapier takes more than 10
# minutes on its 2 cores); tests/sweep_cli.rs checks the stages and the paths copied.

FROM rust:1.88-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY .cargo .cargo
COPY src src
COPY crates crates
COPY benches benches
COPY scenes scenes
COPY data data
COPY tests tests
RUN cargo build --release --locked --bin tracksim

FROM debian:bookworm-slim AS run
COPY --from=build /src/target/release/tracksim /usr/local/bin/tracksim
COPY --from=build /src/scenes /opt/tracksim/scenes
COPY --from=build /src/data /opt/tracksim/data
WORKDIR /work
ENTRYPOINT ["tracksim"]
CMD ["--help"]
