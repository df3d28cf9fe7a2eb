// server/http/openapi.json is a valid OpenAPI 3 document, and it is true: every operation in
// it is answered by the real server with one of its documented statuses. (That every route the
// router answers is in the document is checked by tests/server/http/router_test.cpp.)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import SwaggerParser from '@apidevtools/swagger-parser';
import { startServer, createRoom, SAMPLE_SCORE } from './server.mjs';

const DOC_PATH = new URL('../../../server/http/openapi.json', import.meta.url);
let server;
before(async () => { server = await startServer(); });
after(async () => { await server.stop(); });

// A tiny recording whose bytes have the signature of `type` (the service checks it).
function sampleRecording(type = 'audio/mpeg') {
  if (type !== 'audio/mpeg') throw new Error(`no sample recording of type ${type}`);
  return new Uint8Array([0x49, 0x44, 0x33, 4, 0, 0, 0, 0, 0, 0]);  // an ID3v2 tag
}
// A stored avatar (POST /api/avatars): the service's own, as /api/avatar.glb serves it.
async function postAvatar(base) {
  const glb = await (await fetch(`${base}/api/avatar.glb`)).arrayBuffer();
  const r = await fetch(`${base}/api/avatars`, {
    method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: glb });
  if (r.status !== 201) throw new Error(`POST avatar: ${r.status}`);
  return (await r.json()).id;
}
async function putMusic(base, scoreId) {
  const r = await fetch(`${base}/api/scores/${scoreId}/music`, {
    method: 'PUT', headers: { 'content-type': 'audio/mpeg' }, body: sampleRecording() });
  if (r.status !== 201 && r.status !== 200) throw new Error(`PUT music: ${r.status}`);
}

test('the document validates as OpenAPI 3', async () => {
  const doc = JSON.parse(readFileSync(DOC_PATH, 'utf8'));
  const api = await SwaggerParser.validate(doc);
  assert.match(api.openapi, /^3\./);
});

test('the server serves the same document', async () => {
  const served = await (await fetch(`${server.base}/api/openapi.json`)).text();
  assert.equal(served, readFileSync(DOC_PATH, 'utf8'));
});

test('every documented operation is answered with a documented status', async () => {
  const doc = JSON.parse(readFileSync(DOC_PATH, 'utf8'));
  const methods = ['get', 'put', 'post', 'delete', 'patch', 'head', 'options'];
  let operations = 0;
  for (const [path, item] of Object.entries(doc.paths)) {
    for (const method of methods) {
      const op = item[method];
      if (!op) continue;
      // fresh resources for each operation, so that a DELETE does not spoil the next one
      const { score, room } = await createRoom(server.base);
      const id = path.includes('/rooms/') ? room.id
        : path.includes('/avatars/') ? await postAvatar(server.base) : score.id;
      const url = path.replace('{id}', id);
      const init = { method: method.toUpperCase(), headers: {} };
      const content = op.requestBody && Object.keys(op.requestBody.content)[0];
      if (path.endsWith('/music') && method !== 'put') await putMusic(server.base, score.id);
      if (content === 'text/plain') init.body = SAMPLE_SCORE;
      if (content && content.startsWith('audio/')) init.body = sampleRecording(content);
      if (content === 'model/gltf-binary') {
        init.body = await (await fetch(`${server.base}/api/avatar.glb`)).arrayBuffer();
      }
      if (content === 'application/json') {
        init.body = JSON.stringify(path.endsWith('/alignment') ? { offset: 1.5 } : { score_id: score.id });
      }
      if (content) init.headers['content-type'] = content;
      const res = await fetch(`${server.base}${url}`, init);
      const documented = Object.keys(op.responses);
      assert.ok(documented.includes(String(res.status)),
        `${method.toUpperCase()} ${url}: ${res.status} is not documented (${documented})`);
      assert.ok(res.status < 400 || res.status === 426 || res.status === 501,
        `${method.toUpperCase()} ${url} with valid input: ${res.status}`);
      if (res.status >= 400) {
        assert.equal(res.headers.get('content-type'), 'application/problem+json');
      }
      operations++;
    }
  }
  assert.ok(operations >= 17);
});

test('an undocumented path is a 404 problem', async () => {
  const res = await fetch(`${server.base}/api/undocumented`);
  assert.equal(res.status, 404);
  assert.equal(res.headers.get('content-type'), 'application/problem+json');
});

// What API tools (client generators, linters such as Redocly's) need of the document.
test('every operation has a unique operationId and declares its security', () => {
  const doc = JSON.parse(readFileSync(DOC_PATH, 'utf8'));
  const ids = new Set();
  for (const [path, item] of Object.entries(doc.paths)) {
    for (const method of ['get', 'put', 'post', 'delete']) {
      const op = item[method];
      if (!op) continue;
      assert.match(op.operationId ?? '', /^[a-z][A-Za-z]+$/, `${method} ${path}`);
      assert.ok(!ids.has(op.operationId), `operationId ${op.operationId} twice`);
      ids.add(op.operationId);
      assert.ok(Array.isArray(op.security), `${method} ${path} declares no security`);
      if (method !== 'get') assert.ok(op.security.some((s) => s.token), `${method} ${path}`);
      assert.ok(op.responses['400'], `${method} ${path}: a bad query is 400`);
    }
  }
  const problem = doc.components.schemas.Problem.properties.type;
  assert.ok(problem.enum.includes('urn:arabesque:problem:invalid-token'));
});

test('HEAD is answered wherever GET is documented, with the same status and no body', async () => {
  const doc = JSON.parse(readFileSync(DOC_PATH, 'utf8'));
  const { score, room } = await createRoom(server.base);
  await putMusic(server.base, score.id);
  for (const [path, item] of Object.entries(doc.paths)) {
    if (!item.get) continue;
    const url = path.replace('{id}', path.includes('/rooms/') ? room.id : score.id);
    const get = await fetch(`${server.base}${url}`);
    await get.arrayBuffer();
    const head = await fetch(`${server.base}${url}`, { method: 'HEAD' });
    assert.equal(head.status, get.status, `HEAD ${url}`);
    assert.equal(head.headers.get('content-type'), get.headers.get('content-type'), `HEAD ${url}`);
    assert.equal((await head.arrayBuffer()).byteLength, 0);
  }
});
