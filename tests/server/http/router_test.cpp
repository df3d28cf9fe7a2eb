#include "server/http/router.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace server::http {
namespace {

TEST(Router, EveryRouteOfTheTable) {
  EXPECT_EQ(match("GET", "/livez").route, Route::livez);
  EXPECT_EQ(match("GET", "/readyz").route, Route::readyz);
  EXPECT_EQ(match("GET", "/metrics").route, Route::metrics);
  EXPECT_EQ(match("GET", "/api/openapi.json").route, Route::openapi);
  EXPECT_EQ(match("GET", "/api/scores").route, Route::scores_list);
  EXPECT_EQ(match("POST", "/api/scores").route, Route::scores_create);
  const Match g = match("GET", "/api/scores/s-12ab?revision=3");
  EXPECT_EQ(g.route, Route::score_get);
  EXPECT_EQ(g.id, "s-12ab");
  EXPECT_EQ(g.query.get("revision"), "3");
  EXPECT_EQ(match("PUT", "/api/scores/x").route, Route::score_put);
  EXPECT_EQ(match("DELETE", "/api/scores/x").route, Route::score_delete);
  EXPECT_EQ(match("GET", "/api/scores/x/poses").route, Route::score_poses);
  EXPECT_EQ(match("GET", "/api/scores/x/export.glb").route, Route::score_export_glb);
  EXPECT_EQ(match("GET", "/api/scores/x/export.bvh").route, Route::score_export_bvh);
  EXPECT_EQ(match("GET", "/api/rooms").route, Route::rooms_list);
  EXPECT_EQ(match("POST", "/api/rooms").route, Route::rooms_create);
  EXPECT_EQ(match("GET", "/api/rooms/r-1").route, Route::room_get);
  EXPECT_EQ(match("DELETE", "/api/rooms/r-1").route, Route::room_delete);
  const Match w = match("GET", "/ws/rooms/r-1?role=conductor");
  EXPECT_EQ(w.route, Route::room_socket);
  EXPECT_EQ(w.id, "r-1");
  EXPECT_EQ(w.query.get("role"), "conductor");
}

TEST(Router, WrongMethodsGive405WithAllow) {
  const Match m = match("PATCH", "/api/scores/x");
  EXPECT_EQ(m.route, Route::method_not_allowed);
  EXPECT_EQ(m.allow, "GET, HEAD, PUT, DELETE, OPTIONS");
  EXPECT_EQ(match("DELETE", "/api/scores").allow, "GET, HEAD, POST, OPTIONS");
  EXPECT_EQ(match("POST", "/livez").route, Route::method_not_allowed);
  EXPECT_EQ(match("POST", "/index.html").allow, "GET, HEAD, OPTIONS");
}

// RFC 9110 §9.3.2: HEAD wherever GET is, routed as the GET.
TEST(Router, HeadIsAnsweredWhereverGetIs) {
  for (const auto& r : routes()) {
    if (r.method != "GET") continue;
    std::string concrete(r.path);
    if (const auto at = concrete.find("{id}"); at != std::string::npos) concrete.replace(at, 4, "x");
    const Match m = match("HEAD", concrete);
    EXPECT_EQ(m.route, r.route) << concrete;
    EXPECT_EQ(m.spec, &r) << concrete;
  }
  EXPECT_EQ(match("HEAD", "/api/scores/x/export.glb?fps=12").route, Route::score_export_glb);
}

// OPTIONS on any path that exists: its methods, for CORS preflights and plain OPTIONS alike.
TEST(Router, OptionsListsThePathsMethods) {
  const Match m = match("OPTIONS", "/api/scores/x");
  EXPECT_EQ(m.route, Route::options);
  EXPECT_EQ(m.allow, "GET, HEAD, PUT, DELETE, OPTIONS");
  EXPECT_EQ(match("OPTIONS", "/api/rooms").allow, "GET, HEAD, POST, OPTIONS");
  EXPECT_EQ(match("OPTIONS", "/app.js").route, Route::options);
  EXPECT_EQ(match("OPTIONS", "/api/nothing").route, Route::not_found);
}

TEST(Router, IdsBreakingThePatternAreBadRequests) {
  for (const std::string& t : std::vector<std::string>{"/api/scores/.hidden", "/api/scores/" + std::string(65, 'a'),
                              "/api/scores/a%20b/poses", "/api/rooms/r%21", "/ws/rooms/.x"}) {
    const Match m = match("GET", t);
    EXPECT_EQ(m.route, Route::bad_request) << t;
    EXPECT_NE(m.error.find("id"), std::string::npos) << m.error;
  }
  EXPECT_EQ(match("DELETE", "/api/scores/.hidden").route, Route::bad_request);
  EXPECT_EQ(match("GET", "/api/scores/" + std::string(64, 'a')).route, Route::score_get);
}

TEST(Router, UnknownPathsAreNotFound) {
  EXPECT_EQ(match("GET", "/api/scores/a%2Fb").route, Route::not_found);
  EXPECT_EQ(match("GET", "/api/scores/x/y").route, Route::not_found);
  EXPECT_EQ(match("GET", "/api/nothing").route, Route::not_found);
  EXPECT_EQ(match("GET", "/ws/rooms").route, Route::not_found);
}

TEST(Router, StaticFilesCannotEscapeTheViewerFolder) {
  EXPECT_EQ(match("GET", "/").file, "index.html");
  EXPECT_EQ(match("GET", "/js/app.js").file, "js/app.js");
  EXPECT_EQ(match("GET", "/sub/").file, "sub/index.html");
  EXPECT_EQ(match("HEAD", "/a%20b.css").file, "a b.css");
  for (const char* t : {"/../etc/passwd", "/%2e%2e/etc/passwd", "/a/../../x", "/.git/config",
                        "/a//b", "/%2E%2E%2Fsecret", "/js/.env"})
    EXPECT_EQ(match("GET", t).route, Route::not_found) << t;
  for (const char* t : {"/a%00b", "/a%5cb", "/%zz", "/%4", "relative", "", "/a%0ab"})
    EXPECT_EQ(match("GET", t).route, Route::bad_request) << t;
}

// A route takes the query keys its table row lists; a misspelt or unknown one is an error, not
// silently ignored (`?units=` on a GLB, `?revison=`).
TEST(Router, UnknownQueryKeysAreBadRequests) {
  EXPECT_EQ(match("GET", "/api/scores/x/export.bvh?dancer=A&revision=2&fps=24&units=cm").route,
            Route::score_export_bvh);
  EXPECT_EQ(match("GET", "/api/scores/x/export.glb?dancer=A&revision=2&fps=24").route,
            Route::score_export_glb);
  const Match units = match("GET", "/api/scores/x/export.glb?units=cm");  // glTF is in metres
  EXPECT_EQ(units.route, Route::bad_request);
  EXPECT_NE(units.error.find("units"), std::string::npos) << units.error;
  EXPECT_NE(units.error.find("revision"), std::string::npos) << "says what it takes: " << units.error;
  EXPECT_EQ(match("GET", "/api/scores/x/export.bvh?fsp=24").route, Route::bad_request);
  EXPECT_EQ(match("GET", "/api/scores/x?revison=2").route, Route::bad_request);
  EXPECT_EQ(match("GET", "/livez?x=1").route, Route::bad_request);
  EXPECT_EQ(match("GET", "/ws/rooms/r-1?role=viewer&token=t").route, Route::room_socket);
  EXPECT_EQ(match("GET", "/app.js?v=3").route, Route::static_file) << "static files take any";
}

// Each row of the table drives the limits the session applies.
TEST(Router, TheTableCarriesBodyLimitsAndInlineAnswers) {
  EXPECT_TRUE(match("POST", "/api/scores").spec->score_body);
  EXPECT_TRUE(match("PUT", "/api/scores/x").spec->score_body);
  EXPECT_FALSE(match("POST", "/api/rooms").spec->score_body);
  EXPECT_TRUE(match("PUT", "/api/scores/x/music").spec->music_body);  // its own limit
  EXPECT_FALSE(match("PUT", "/api/scores/x").spec->music_body);
  EXPECT_EQ(match("HEAD", "/api/scores/x/music").route, Route::score_music_get);
  EXPECT_EQ(match("DELETE", "/api/scores/x/music").route, Route::score_music_delete);
  EXPECT_EQ(match("POST", "/api/scores/x/music").allow, "GET, HEAD, PUT, DELETE, OPTIONS");
  EXPECT_TRUE(match("GET", "/livez").spec->answered_inline);
  EXPECT_TRUE(match("GET", "/metrics").spec->answered_inline);
  EXPECT_FALSE(match("GET", "/api/scores").spec->answered_inline);
  EXPECT_EQ(match("GET", "/index.html").spec, nullptr);
  EXPECT_EQ(route_table().size(), routes().size());
}

TEST(Router, Queries) {
  EXPECT_EQ(match("GET", "/api/scores/x?revision=1&revision=2").route, Route::bad_request);
  EXPECT_EQ(match("GET", "/api/scores/x?a=%zz").route, Route::bad_request);
  const Match m = match("GET", "/index.html?name=a+b%21&flag");
  EXPECT_EQ(m.query.get("name"), "a b!");
  EXPECT_EQ(m.query.get("flag"), "");
  EXPECT_FALSE(m.query.get("other"));
  std::string many = "/livez?";
  for (int i = 0; i < 17; ++i) many += "k" + std::to_string(i) + "=1&";
  EXPECT_EQ(match("GET", many).route, Route::bad_request);
  EXPECT_EQ(match("GET", "/" + std::string(kMaxTargetBytes, 'a')).route, Route::bad_request);
}

TEST(Router, MimeTypes) {
  EXPECT_EQ(mime_type("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("app.MJS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("a.glb"), "model/gltf-binary");
  EXPECT_EQ(mime_type("a.wasm"), "application/wasm");
  EXPECT_EQ(mime_type("noext"), "application/octet-stream");
}

// The OpenAPI document lists exactly the routes the router answers.
TEST(Router, OpenApiDocumentListsExactlyTheRouteTable) {
  std::ifstream in("server/http/openapi.json");
  ASSERT_TRUE(in) << "run from the repository root";
  std::stringstream ss;
  ss << in.rdbuf();
  const auto doc = nlohmann::json::parse(ss.str());
  std::set<std::string> documented, routed;
  for (const auto& [path, item] : doc.at("paths").items())
    for (const auto& [method, op] : item.items()) {
      std::string m = method;
      for (char& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      if (m == "PARAMETERS" || m == "SUMMARY" || m == "DESCRIPTION") continue;
      if (path == "/" || path == "/{file}") continue;  // the viewer's static files
      documented.insert(m + " " + path);
    }
  for (const auto& r : route_table()) {
    routed.insert(std::string(r.method) + " " + std::string(r.path));
    // and the router really answers each template (with a sample id)
    std::string concrete(r.path);
    if (const auto at = concrete.find("{id}"); at != std::string::npos)
      concrete.replace(at, 4, "x-1");
    const Match m = match(r.method, concrete);
    EXPECT_NE(m.route, Route::not_found) << r.method << " " << concrete;
    EXPECT_NE(m.route, Route::method_not_allowed) << r.method << " " << concrete;
    EXPECT_NE(m.route, Route::static_file) << r.method << " " << concrete;
  }
  EXPECT_EQ(documented, routed);
  EXPECT_TRUE(doc.at("paths").contains("/")) << "the viewer at / is documented";
}

}  // namespace
}  // namespace server::http
