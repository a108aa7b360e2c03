#!/usr/bin/env bash
# How long SQLite's full integrity check (what rmxd runs on its store at every start, issue 22) takes
# on a store-shaped file of about SIZE_MB megabytes: half dataset rows (rmx's `datasets` table, 3
# features each), half models small enough to live in their rows (20 KB payloads; larger ones are blob
# files, which the check does not read). Prints the file size and the seconds of `PRAGMA
# integrity_check` and `PRAGMA quick_check`, two runs each, with the file in the page cache (it was
# just written; the machine's caches are not dropped, as that would slow whatever else runs).
# Usage: tools/bench/integrity-check-time.sh [SIZE_MB=1024] [DIR=mktemp]
set -euo pipefail
size_mb=${1:-1024}
dir=${2:-$(mktemp -d /tmp/rmx-icheck.XXXXXX)}
db=$dir/store.db
rows=$(( size_mb * 1024 * 1024 / 2 / 70 ))      # about 70 bytes per dataset row with its index entry
models=$(( size_mb * 1024 * 1024 / 2 / 20600 ))  # 20 KB payload + meta
trap 'rm -rf "$dir"' EXIT
sqlite3 "$db" <<SQL
PRAGMA page_size = 16384;
PRAGMA journal_mode = WAL;
CREATE TABLE dataset_features(name TEXT PRIMARY KEY, features TEXT NOT NULL);
CREATE TABLE datasets(name TEXT NOT NULL REFERENCES dataset_features(name) ON DELETE CASCADE,
  row INTEGER NOT NULL, label TEXT NOT NULL, context_id TEXT, x BLOB NOT NULL, PRIMARY KEY(name, row));
CREATE TABLE models(owner TEXT NOT NULL, learner TEXT NOT NULL, version INTEGER NOT NULL,
  kind TEXT NOT NULL, schema INTEGER NOT NULL, checksum TEXT NOT NULL, meta BLOB NOT NULL, payload BLOB NOT NULL,
  own INTEGER NOT NULL, status TEXT NOT NULL, stored_at_ms INTEGER NOT NULL, file_bytes INTEGER,
  PRIMARY KEY(owner, learner, version));
INSERT INTO dataset_features VALUES('color', 'r,g,b');
WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < $rows)
  INSERT INTO datasets SELECT 'color', i, 'label' || (i % 7), NULL, randomblob(24) FROM n;
WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < $models)
  INSERT INTO models SELECT 'robot-' || (i % 5), 'color', i, 'property', 2, hex(randomblob(32)), randomblob(300),
    randomblob(20000), 0, 'received', i, NULL FROM n;
PRAGMA wal_checkpoint(TRUNCATE);
SQL
bytes=$(stat -c %s "$db")
time_of() {  # PRAGMA -> seconds
  local t0 t1
  t0=$(date +%s.%N)
  out=$(sqlite3 "$db" "PRAGMA $1")
  t1=$(date +%s.%N)
  [ "$out" = ok ] || { echo "unexpected: $out" >&2; exit 1; }
  echo "$t1 - $t0" | bc -l | xargs printf '%.2f'
}
echo "file_bytes=$bytes dataset_rows=$rows models=$models"
for p in integrity_check quick_check; do
  echo "$p run1_s=$(time_of "$p") run2_s=$(time_of "$p")"
done
