#!/usr/bin/env python3
"""Validates a JSON document against a JSON Schema: validate_json.py SCHEMA DOCUMENT.
A DOCUMENT ending in .jsonl holds one JSON object per line, each validated (an empty file is
invalid). Exit 0 when valid; 1 with the validation errors on stderr otherwise."""
import json
import sys

import jsonschema


def main() -> int:
    schema_path, doc_path = sys.argv[1], sys.argv[2]
    with open(schema_path, encoding="utf-8") as f:
        schema = json.load(f)
    with open(doc_path, encoding="utf-8") as f:
        if doc_path.endswith(".jsonl"):
            docs = [(f"{doc_path}:{n}", json.loads(line)) for n, line in enumerate(f, 1)]
        else:
            docs = [(doc_path, json.load(f))]
    if not docs:
        print(f"{doc_path}: no JSON lines", file=sys.stderr)
        return 1
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    failed = False
    for where, doc in docs:
        errors = sorted(cls(schema).iter_errors(doc), key=lambda e: list(e.path))
        for e in errors:
            print(f"{where}: {'/'.join(map(str, e.path)) or '<root>'}: {e.message}",
                  file=sys.stderr)
        failed = failed or bool(errors)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
