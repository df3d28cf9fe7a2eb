// Copies what the page imports into vendor/ (git-ignored), so `arabesque serve` can serve the
// viewer as plain static files with no build step. Run by `npm ci` (postinstall) and by
// `npm run vendor`. Source:
//   node_modules/three  -> vendor/three/ (three.module.js + three.core.js, and the addons the
//                          page uses, with the same relative layout as three/examples/jsm)
// The room protocol's decoder is not copied: `arabesque serve` serves the one it was built with
// at /proto/arabesque-proto.mjs.
import { copyFileSync, mkdirSync, existsSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(dirname(fileURLToPath(import.meta.url)));
const three = join(here, 'node_modules', 'three');
const out = join(here, 'vendor');

const files = [
  ['build/three.module.js', 'three/three.module.js'],
  ['build/three.core.js', 'three/three.core.js'],
  ['LICENSE', 'three/LICENSE'],
  ['examples/jsm/loaders/GLTFLoader.js', 'three/addons/loaders/GLTFLoader.js'],
  ['examples/jsm/controls/OrbitControls.js', 'three/addons/controls/OrbitControls.js'],
  ['examples/jsm/utils/BufferGeometryUtils.js', 'three/addons/utils/BufferGeometryUtils.js'],
  ['examples/jsm/utils/SkeletonUtils.js', 'three/addons/utils/SkeletonUtils.js'],
];

if (!existsSync(three)) {
  console.error('vendor: node_modules/three is missing; run npm ci in web-viewer/ first');
  process.exit(1);
}
rmSync(out, { recursive: true, force: true });
for (const [from, to] of files) {
  mkdirSync(dirname(join(out, to)), { recursive: true });
  copyFileSync(join(three, from), join(out, to));
}
console.log(`vendor: ${files.length} files in ${out}`);
