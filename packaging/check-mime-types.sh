#!/bin/sh
# Checks packaging/desktop/boresight-mime.xml as a desktop would read it: builds a MIME database
# of the system's freedesktop.org types plus boresight's in a scratch folder and asks gio the
# type of a session, a flight manifest and an unrelated YAML file. Exit 77 (skipped) without
# update-mime-database, gio or the freedesktop.org types.
set -eu
xml="$1"
base=/usr/share/mime/packages/freedesktop.org.xml
command -v update-mime-database >/dev/null && command -v gio >/dev/null && [ -f "$base" ] ||
  exit 77
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/mime/packages" "$scratch/files"
cp "$base" "$scratch/mime/packages/"
cp "$xml" "$scratch/mime/packages/boresight.xml"
update-mime-database "$scratch/mime" >/dev/null 2>&1
printf '{"format": "boresight-session", "version": 2}\n' >"$scratch/files/survey.bsession.json"
printf 'boresight_flight: 1\n' >"$scratch/files/flight.yaml"
printf 'boresight_flight: 1\n' >"$scratch/files/roof.flight.yaml"
printf 'a: 1\n' >"$scratch/files/other.yaml"
type_of() {
  XDG_DATA_DIRS="$scratch" XDG_DATA_HOME="$scratch/none" \
    gio info -a standard::content-type "$scratch/files/$1" | sed -n 's/.*content-type: //p'
}
status=0
expect() {
  got="$(type_of "$1")"
  if [ "$got" != "$2" ]; then
    echo "$1: $got, expected $2" >&2
    status=1
  else
    echo "$1: $got"
  fi
}
expect survey.bsession.json application/x-boresight-session+json
expect flight.yaml application/x-boresight-flight+yaml
expect roof.flight.yaml application/x-boresight-flight+yaml
expect other.yaml application/x-yaml
exit $status
