#!/usr/bin/env node
// Validates glTF / GLB files with the Khronos glTF Validator.
// Usage: node validate-gltf.mjs [--strict] FILE...
// Prints one summary line per file and every issue (errors, warnings, infos, hints) with its code
// and JSON pointer. Exit status: 0 when no file has an error, 1 when any has, 2 on usage or I/O
// failure, 77 when the gltf-validator package is not installed (run scripts/setup.sh) — except
// under CI (CI=true), where a missing validator is a failure, never a skip.
// Warnings never fail the run, unless --strict: then any warning or info is counted as an error
// (the tools' own reports should be empty).
import { readFile } from 'node:fs/promises';
import path from 'node:path';

let validator;
try {
  validator = (await import('gltf-validator')).default;
} catch {
  console.error('validate-gltf: the gltf-validator package is missing; run scripts/setup.sh');
  process.exit(process.env.CI ? 1 : 77);
}

const SEVERITY = ['error', 'warning', 'info', 'hint'];

async function validateFile(file) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then(
        (data) => new Uint8Array(data),
      ),
  });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  const info = report.info ?? {};
  console.log(
    `${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints` +
      ` (${info.totalVertexCount ?? '?'} vertices, ${info.totalTriangleCount ?? '?'} triangles,` +
      ` ${info.animationCount ?? 0} animations; validator ${report.validatorVersion})`,
  );
  for (const m of messages) {
    console.log(`  ${SEVERITY[m.severity] ?? m.severity}: ${m.code} ${m.pointer ?? ''} ${m.message}`);
  }
  return strict ? numErrors + numWarnings + numInfos : numErrors;
}

const strict = process.argv[2] === '--strict';
const files = process.argv.slice(strict ? 3 : 2);
if (files.length === 0) {
  console.error('usage: node validate-gltf.mjs FILE...');
  process.exit(2);
}
let errors = 0;
for (const f of files) {
  try {
    errors += await validateFile(f);
  } catch (e) {
    console.error(`${f}: cannot validate: ${e}`);
    process.exit(2);
  }
}
process.exit(errors > 0 ? 1 : 0);
