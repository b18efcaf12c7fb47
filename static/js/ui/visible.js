/**
 * Run work the first time an element comes into view (an IntersectionObserver, the page's scrolling
 * panels included), so panels below the fold cost the server nothing while the editor boots.
 */

/** Call `fn()` once, when `element` is first within `margin` of the viewport. */
export function whenVisible(element, fn, margin = "200px") {
  const observer = new IntersectionObserver((entries) => {
    if (!entries.some((entry) => entry.isIntersecting)) return;
    observer.disconnect();
    fn();
  }, { rootMargin: margin });
  observer.observe(element);
}
