//! GGX microfacets with the film as their Fresnel term (beyond the paper; issue 14; in
//! progress).
