#!/usr/bin/env bash
# Installs the official BIDS validator (npm package bids-validator, pinned below) into DIR, for
# the `bids` tests: DIR/node_modules/bids-validator/bin/bids-validator, run with Debian's Node.js
# (package nodejs, which provides npm). Never installs anything globally.
#
# The package's published program is one bundled file (dist/commonjs/cli.js) that needs only
# Node's own modules, but its package.json lists its build tools (jest, lerna, next, ...) as
# dependencies: `npm install` fetches about 900 packages (700 MB, 90 s) that the program never
# loads. So this fetches the package alone with `npm pack`, checks the tarball against the
# registry's sha512 integrity pinned here, and unpacks it where Node finds it by its name.
#
# Idempotent: does nothing when DIR already holds this version.
# usage: tools/install-bids-validator.sh DIR
set -euo pipefail

version=1.15.0
integrity='sha512-gZ0UUTLBt5L3nuhLia/VfvK5OaM0yoTBPJvGmC4slQ8yDzpanWZOHHBS+PAua0riQ7Cwa51HER/Fnd9v17MHUw=='

if [[ $# -ne 1 ]]; then
  echo "usage: $0 DIR" >&2
  exit 2
fi
dir="$1"
package="$dir/node_modules/bids-validator"
bin="$package/bin/bids-validator"

for tool in node npm tar; do
  if ! command -v "$tool" >/dev/null; then
    echo "install-bids-validator: '$tool' not found; expected Debian's nodejs package (make deps)" >&2
    exit 1
  fi
done

if [[ -x "$bin" ]] && node -e "process.exit(require('$package/package.json').version === '$version' ? 0 : 1)"; then
  echo "bids-validator $version already in $dir"
  exit 0
fi

mkdir -p "$dir"
work="$(mktemp -d "$dir/.install.XXXXXX")"
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "bids-validator@$version" >/dev/null)
tarball="$work/bids-validator-$version.tgz"
got="sha512-$(node -e "process.stdout.write(require('crypto').createHash('sha512').update(require('fs').readFileSync(process.argv[1])).digest('base64'))" "$tarball")"
if [[ "$got" != "$integrity" ]]; then
  echo "install-bids-validator: bids-validator-$version.tgz has integrity $got; expected $integrity" >&2
  exit 1
fi
mkdir -p "$work/package"
tar -xzf "$tarball" -C "$work/package" --strip-components=1
rm -rf "$package"
mkdir -p "$dir/node_modules"
mv "$work/package" "$package"
echo "bids-validator $("$bin" --version) installed in $dir"
