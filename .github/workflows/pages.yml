# Publishes the lab as a GitHub Pages project page (https://OWNER.github.io/REPO/).
# Builds dist/ from a clean checkout with the project's own bootstrap and `./lab build`
# (trunk 0.21.14, wasm-bindgen-cli at the Cargo.lock version, wasm-opt from npm binaryen;
# no browsers), uploads dist/ as the Pages artifact and deploys it.
# Once: Settings → Pages → Source: "GitHub Actions".
name: pages

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

# One deploy at a time; a newer push waits for the running one instead of cancelling it.
concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4

      - uses: actions/setup-node@v4
        with:
          node-version: 20

      - name: Rust stable with the wasm target
        run: |
          rustup toolchain install stable --profile minimal --target wasm32-unknown-unknown
          rustup default stable

      # The two cargo installs of the bootstrap (trunk, wasm-bindgen-cli) take minutes: keep them.
      - name: Cache trunk, wasm-bindgen-cli and target/
        uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/bin/trunk
            ~/.cargo/bin/wasm-bindgen
            ~/.cargo/bin/wasm-bindgen-test-runner
            ~/.cargo/bin/wasm2es6js
            ~/.cargo/registry/index
            ~/.cargo/registry/cache
            target
          key: lab-${{ runner.os }}-${{ hashFiles('Cargo.lock', 'scripts/bootstrap.sh') }}
          restore-keys: lab-${{ runner.os }}-

      # Bootstrap (build tools only, no browsers) + trunk release build + sw.js stamped by
      # Trunk's post_build hook (scripts/stamp-sw.mjs).
      - name: Build dist/
        run: ./lab build

      - uses: actions/configure-pages@v5

      - uses: actions/upload-pages-artifact@v3
        with:
          path: dist

  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
