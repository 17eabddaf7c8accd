// The viewer's script (three.js and clients/viewer/src, bundled by esbuild at
// build time) as compiled into the binary.
#ifndef AUVHUNT_CLIENTS_VIEWER_VIEWER_BUNDLE_H_
#define AUVHUNT_CLIENTS_VIEWER_VIEWER_BUNDLE_H_

#include <string_view>

namespace auvhunt::viewer {

// The whole minified script, ready to sit inside a <script> element.
std::string_view ViewerBundle();

}  // namespace auvhunt::viewer

#endif  // AUVHUNT_CLIENTS_VIEWER_VIEWER_BUNDLE_H_
