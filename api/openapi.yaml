openapi: 3.0.3
info:
  title: brdfmapd
  version: 0.1.0
  description: |
    The brdfmap fitting service. Clients upload a measured BRDF table, the service fits the
    semi-parametric Ashikhmin-Shirley model (Hara, Inoue and Urahama) by MAP-EM on a bounded
    worker pool, and serves the fitted parameters, reconstructed tables, evaluations, sphere
    previews and plots.

    * Angles at this interface are degrees; BRDF values are f_r in 1/sr, linear RGB.
    * Every error is an RFC 9457 problem document (`application/problem+json`), including 404
      for unknown paths and 405 (with `Allow`) for a known path with the wrong method.
    * When the service runs with a bearer token, every endpoint except `/livez`, `/readyz` and
      the viewer page `/` needs `Authorization: Bearer TOKEN`.
    * Every request may carry `X-Request-ID` (1-128 characters of `A-Za-z0-9._-`); the response
      echoes it, or carries a generated one.
    * Every answer of a route handler carries `Server-Timing: app;dur=MS` (the handler's wall
      time in milliseconds, a body streamed afterwards not included) and, when the request used
      the job database (`--store postgres`), `, db;dur=MS`: the part of it spent waiting for a
      database connection and on the statements.
    * Every response carries `X-Content-Type-Options: nosniff`. A request whose framing is
      ambiguous (bad chunk syntax, chunk data not followed by CRLF, whitespace before a colon,
      obs-fold, bare LF, duplicate or conflicting lengths) is answered 400 and its connection
      closed; header values (the token, `Idempotency-Key`) are compared as sent, never
      percent-decoded.
    * Every query parameter has a default, so the bare URL works. Unknown query parameters are
      rejected with 400.
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
tags:
  - name: fits
  - name: results
  - name: probes
  - name: viewer

paths:
  /v1/fits:
    post:
      tags: [fits]
      operationId: createFit
      summary: Upload a table and queue a fit
      description: |
        The body is the table as received. It is stored in the data directory before the answer
        is sent, so an accepted job survives a restart (also `kill -9`). The fit runs on the
        worker pool; the answer is `202 Accepted` with `Location: /v1/fits/{id}`.
        With `Prefer: wait=N` (RFC 7240, N in seconds, at most 60) the service waits up to N
        seconds and answers `200` with the finished resource when the fit is done in time
        (and `Preference-Applied: wait=N`).
        With `Idempotency-Key` a retry of the same upload returns the job created the first
        time (`200`, header `Idempotent-Replayed: true`) instead of a new one; the same key
        with a different body or options is a `422`.
      parameters:
        - name: format
          in: query
          description: |
            Table format. `auto` detects it from the content (and size): CSV, JSON, UTIA .bin,
            MERL .binary, ASTM text or an RGL tensor file (.bsdf). `text/csv` and
            `application/json` bodies need no format. `bin`, `binary` and `bsdf` are aliases
            of utia, merl and rgl, as on the command line (the job records the format's own
            name).
          schema: {type: string, enum: [auto, csv, json, utia, merl, astm, rgl, bin, binary, bsdf], default: auto}
        - name: encoding
          in: query
          description: Value encoding of a UTIA .bin upload (linear, srgb, or utia_scaled, the 1/140-scaled variant).
          schema: {type: string, enum: [linear, srgb, utia_scaled], default: linear}
        - name: name
          in: query
          description: Source name recorded with the job and used in error messages.
          schema: {type: string, default: upload, maxLength: 200}
        - name: quality
          in: query
          description: |
            Fit options: each one is a row of the option table (docs/fitting.md, section
            Options, the same as `brdfmap fit`'s flags and
            fit.json's `options`). An unknown name or a malformed or out-of-range value is a 400.
            `quality` is the preset for grid resolutions, M, N and iteration caps.
          schema: {type: string, enum: [draft, standard, high], default: standard}
        - name: M
          in: query
          description: M, the number of components of u; 0 = from the quality preset. At most --max-components.
          schema: {type: integer, minimum: 0, maximum: 256, default: 0}
        - name: N
          in: query
          description: N, the number of components of v; 0 = from the quality preset. At most --max-components.
          schema: {type: integer, minimum: 0, maximum: 256, default: 0}
        - name: missing
          in: query
          description: How unobserved (theta_h, phi_h) cells are treated.
          schema: {type: string, enum: [prior, em, both], default: em}
        - name: prior_weight
          in: query
          description: Strength w_u of the Dirichlet prior on u (eq. 19), a fraction of the data's mass.
          schema: {type: number, minimum: 0, maximum: 1000, default: 0.05}
        - name: rs
          in: query
          description: Candidate range of the Fresnel reflectance R_s.
          schema: {type: string, enum: [metal, dielectric, auto], default: auto}
        - name: density
          in: query
          description: |
            Microfacet density family (docs/fitting.md, density forms): `elliptical` (an elliptical radial
            profile, exactly GGX for one profile, with fitted axes alpha_x, alpha_y), `disk`,
            `separable` (the paper's form) or `slope`.
          schema: {type: string, enum: [elliptical, disk, separable, slope], default: elliptical}
        - name: amplitude
          in: query
          description: |
            How the specular amplitude F_c(c) = fresnel_r0[c] + fresnel_rise[c] (1 - c)^n,
            c = k1.h (n: rise_exponent), is fitted per channel: `free` (both >= 0), `bounded` (also
            fresnel_r0 + fresnel_rise <= 1, so F never exceeds 1), `schlick` (the paper:
            fresnel_rise = 1 - fresnel_r0, R_s from the candidate grid).
          schema: {type: string, enum: [free, bounded, schlick], default: free}
        - name: rise_exponent
          in: query
          description: |
            The exponent n of the amplitude's rise, F_c(c) = fresnel_r0[c] + fresnel_rise[c]
            (1 - c)^n: `auto` (once the amplitude dims towards grazing the closed-form profile fits
            both and keeps n = 1 only when it reproduces the samples more than 5 % better in
            weighted squared error; otherwise, and for the mixture profile, n = 5), `5` (Schlick's Fresnel rise), `1` (linear: with
            fresnel_rise = -fresnel_r0, F = fresnel_r0 c, a lobe that brightens towards grazing
            like a Ward or sheen lobe rather than a shadowed microfacet lobe). Not `1` with
            amplitude `schlick`. parameters.fresnel_exponent holds the n fitted and
            diagnostics.amplitude_reason says why.
          schema: {type: string, enum: [auto, '5', '1'], default: auto}
        - name: isotropy
          in: query
          description: |
            Whether the density may differ between azimuths: `auto` (decided from the data;
            the result's diagnostics.isotropic and isotropy_reason say what was decided),
            `isotropic` (rotation invariant about the normal), `anisotropic`.
          schema: {type: string, enum: [auto, isotropic, anisotropic], default: auto}
        - name: profile
          in: query
          description: |
            The elliptical density's radial profile: `auto` (the closed form first; the mixture is
            tried only when the closed form misses the observed samples by more than 5 % relative
            RMS, and kept only when it reproduces them more than 10 % better;
            diagnostics.profile_reason says which and why), `student-t` (the closed form: a
            Student-t slope distribution, GGX to Beckmann, two shape numbers), `mixture` (the
            semi-parametric constrained mixture).
          schema: {type: string, enum: [auto, student-t, mixture], default: auto}
        - name: tail_index
          in: query
          description: |
            The closed-form profile's tail index nu: `auto` (the lobe is refined as GGX, nu = 1,
            with Smith masking -- roughness, axes' angle, rho_d and amplitude fitted to the
            samples by Levenberg-Marquardt -- and kept unless the free nu reproduces the samples
            more than 2 % better in weighted squared error; diagnostics.tail_reason gives both
            errors), `ggx` (nu = 1 whenever the refinement is admissible), `free` (nu as the
            closed form fitted it). GGX is tried for one shared lobe with the rise exponent 5 and
            amplitude free or bounded.
          schema: {type: string, enum: [auto, ggx, free], default: auto}
        - name: noise_weighting
          in: query
          description: |
            The GGX refinement on noisy samples: `auto` (when the kept GGX lobe leaves residuals
            above rounding, the noise var = sigma_a^2 + (sigma_r f)^2 is estimated from them and
            the lobe refitted with each sample's weight cos^2 theta_i divided by its variance;
            diagnostics.noise gives sigma_a, sigma_r and whether the refit was taken), `off`
            (the weight is cos^2 theta_i alone).
          schema: {type: string, enum: [auto, 'off'], default: auto}
        - name: log_ratio_stage
          in: query
          description: |
            The robust log-ratio stage for measurements: an isotropic GGX lobe, an amplitude
            bounded by F <= 1 at every angle and a body reflection (lambert or coated), fitted to
            ln((f + 1e-3) / (m + 1e-3)) with this robust loss, rho_d kept at or above a quarter of
            the measured floor; it replaces the pipeline's model when it predicts held-out rows
            (every 5th sample) more than 10 % better in log-ratio RMS (diagnostics.log_ratio), and
            a pipeline model that breaks a bound (F above 1, rho_d under a quarter of the measured
            floor, an anisotropic lobe on a one-phi_i table) always or when within 1.1-1.5x of its
            held-out error. `off` skips it.
          schema: {type: string, enum: [soft-l1, huber, cauchy, squared, 'off'], default: soft-l1}
        - name: body
          in: query
          description: |
            The log-ratio stage's body reflection: `auto` (lambert, or the better of coated and
            shadowed when it predicts the held-out rows more than 2 % better), `lambert` (rho_d /
            pi), `coated` (rho_d / pi (1 - s (1 - cos theta_i)^5) (1 - s (1 - cos theta_o)^5), s
            fitted in [0, 1]), `shadowed` (rho_d / pi (1 - s (1 - cos theta_i) (1 - cos theta_o)):
            falls only where both directions are grazing).
          schema: {type: string, enum: [auto, lambert, coated, shadowed], default: auto}
        - name: rise
          in: query
          description: |
            The log-ratio stage's amplitude F = F(0) + rise (1 - k1.h)^5 across the channels:
            `neutral`, one F for every channel (a dielectric's highlight has no colour of its own);
            `shared`, one rise for every channel (a clear coat's or a dielectric's Fresnel rises
            alike at every wavelength; F(0) stays per channel); `per-channel`; or `auto`, neutral
            unless F(0) per channel (with a shared rise) predicts the screening's held-out rows more
            than 3 % better (a metal's coloured F(0)). A table measured up to theta_i = 60 deg
            barely sees the rise, and fitted per channel it colours every grazing highlight
            (docs/method.md).
          schema: {type: string, enum: [auto, neutral, shared, per-channel], default: auto}
        - name: instrument_artifacts
          in: query
          description: |
            A wavelength column that stays lobe-bright towards grazing while the other columns
            fall (a goniometer's artifact, found from the values of fine scans; docs/formats.md):
            `exclude` leaves its samples out of the fit and a note in diagnostics.notes says how
            many and where, `keep` fits them like every sample.
          schema: {type: string, enum: [exclude, keep], default: exclude}
        - name: measured_response
          in: query
          description: |
            The instrument's response (docs/method.md "The measured response"), fitted with the
            material and kept apart from it: `auto` tries the sample's tilt, and the spot the peak
            was read through where the upload names an instrument whose spot is known (an ASTM
            SYSTEM_NAME of a Light Tec Mini-Diff: a Gaussian in the projected disk, and the rows
            read through its lens's calibrated distortion unless they ask for another; of a
            gonioreflectometer: a cone about each direction); `on` tries the spot on both charts
            and a lens's distortion whatever the instrument; `off` reads the values as the
            material's. The fit document's
            `measured_response` names what was kept; parameters, renders and exports are the material.
          schema: {type: string, enum: [auto, 'on', 'off'], default: auto}
        - name: lens
          in: query
          description: |
            How a lens-imaging instrument's recorded outgoing directions are read (docs/method.md
            "The measured response": the lens's radial distortion kappa). `auto` reads a Light Tec
            Mini-Diff's rows (ASTM SYSTEM_NAME) through its lens's calibration unless they ask for
            another distortion, and every other upload as recorded; `fit` lets the rows choose the
            distortion, from none, whatever the instrument; `recorded` reads them as recorded. With
            `measured_response=off` every upload is read as recorded.
          schema: {type: string, enum: [auto, fit, recorded], default: auto}
        - name: phi_period
          in: query
          description: Period of phi_h in degrees, 360 divided by a whole number (180 for half-turn-symmetric materials).
          schema: {type: number, minimum: 0, exclusiveMinimum: true, maximum: 360, default: 360}
        - name: per_channel
          in: query
          description: Fit one lobe shape per colour channel instead of a shared one.
          schema: {type: boolean, default: false}
        - name: printed_appendix_update
          in: query
          description: Reproduce the paper's printed M-step (for comparisons only).
          schema: {type: boolean, default: false}
        - name: theta_bins
          in: query
          description: theta_h grid resolution of the observed distribution; 0 = from the preset, otherwise at least 8.
          schema: {type: integer, minimum: 0, maximum: 2048, default: 0}
        - name: phi_bins
          in: query
          description: phi_h grid resolution; 0 = from the preset, otherwise at least 8.
          schema: {type: integer, minimum: 0, maximum: 2048, default: 0}
        - name: max_outer_iterations
          in: query
          description: Cap of the outer (EM / shadowing / Fresnel) loop; 0 = from the preset.
          schema: {type: integer, minimum: 0, maximum: 1000, default: 0}
        - name: max_inner_iterations
          in: query
          description: Cap of the EM iterations per outer iteration; 0 = from the preset.
          schema: {type: integer, minimum: 0, maximum: 100000, default: 0}
        - name: tolerance
          in: query
          description: Relative change that stops the outer loop; 0 = from the preset.
          schema: {type: number, minimum: 0, maximum: 1, exclusiveMaximum: true, default: 0}
        - name: Prefer
          in: header
          description: '`wait=N`: wait up to N seconds (0-60) for the fit to finish.'
          schema: {type: string, example: wait=10}
        - name: Idempotency-Key
          in: header
          description: 1-128 printable ASCII characters identifying this upload for safe retries.
          schema: {type: string, maxLength: 128}
      requestBody:
        required: true
        content:
          text/csv:
            schema: {type: string}
            example: |
              theta_i,phi_i,theta_o,phi_o,r,g,b
              0,0,0,0,0.31,0.30,0.29
          application/json:
            schema: {$ref: '#/components/schemas/TableDocument'}
          application/octet-stream:
            schema: {type: string, format: binary}
      responses:
        '200':
          description: 'The fit finished within the Prefer wait time, or an idempotent replay.'
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Fit'}
        '202':
          description: Accepted and queued.
          headers:
            Location:
              schema: {type: string, example: /v1/fits/3f2a9c0d4b5e6f71}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Fit'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '411': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Busy'}
        '507':
          description: The data directory is full; the upload was not stored (nothing already stored is touched). Retry after freeing space.
          headers:
            Retry-After:
              schema: {type: integer, example: 60}
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        default: {$ref: '#/components/responses/Problem'}
    get:
      tags: [fits]
      operationId: listFits
      summary: List the fits, newest first
      description: |
        One page of at most `limit` fits. When more follow, `links.next` is the URL of the next
        page: the same `limit` and `status` with `after` = the id of this page's last fit. The
        order is stable, so fits created while paging do not shift later pages (they are newer
        and come before the first page).
      parameters:
        - name: status
          in: query
          description: Only fits with this status (default all).
          schema: {$ref: '#/components/schemas/FitStatus'}
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 1000, default: 100}
        - name: after
          in: query
          description: |
            Cursor: list the fits that come after this fit (its id) in newest-first order. An
            id that names no fit (for example one deleted meanwhile) is a 400.
          schema: {type: string, pattern: '^[0-9a-f]{16}$'}
      responses:
        '200':
          description: The fits (without parameters or diagnostics).
          content:
            application/json:
              schema:
                type: object
                required: [fits]
                properties:
                  fits:
                    type: array
                    items: {$ref: '#/components/schemas/Fit'}
                  links:
                    type: object
                    description: Present when more fits follow this page.
                    required: [next]
                    properties:
                      next:
                        type: string
                        description: URL of the next page (`/v1/fits?limit=N[&status=S]&after=ID`).
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/StoreUnavailable'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [fits]
      operationId: getFit
      summary: Status, progress, timings, options, and the result when done
      responses:
        '200':
          description: The job resource.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Fit'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '503': {$ref: '#/components/responses/StoreUnavailable'}
        default: {$ref: '#/components/responses/Problem'}
    delete:
      tags: [fits]
      operationId: deleteFit
      summary: Cancel a queued or running fit, or remove a finished one
      description: |
        A queued or running fit is cancelled (`200`, status `cancelled`; a running fit stops at
        its next progress report). A finished fit (succeeded, failed or cancelled) is removed
        with its upload and result (`204`). The change is stored before it is answered: a
        removed fit never comes back after a restart, and when the data directory cannot store
        it (disk full, read-only) the answer is `507` and the fit is left as it was. Of
        concurrent DELETEs of one fit, one removes it and the others get `404` (or the same
        cancellation).
      responses:
        '200':
          description: Cancelled.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Fit'}
        '204': {description: Removed.}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '507':
          description: The data directory cannot store the change; nothing changed.
          headers:
            Retry-After: {schema: {type: integer}}
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '503': {$ref: '#/components/responses/StoreUnavailable'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/table:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: getReconstructedTable
      summary: The fitted BRDF sampled on a regular grid
      description: |
        The grid has theta_i, theta_o = 0, theta_step, ... <= theta_max and
        phi_i, phi_o = 0, phi_step, ... < 360 (degrees). `format=utia` always writes the UTIA
        grid (15 deg, 7.5 deg, up to 75 deg); step options other than those are a 400 there.
      parameters:
        - name: format
          in: query
          schema: {type: string, enum: [csv, json, utia], default: csv}
        - name: theta_step
          in: query
          schema: {type: number, minimum: 0.5, maximum: 90, default: 15}
        - name: phi_step
          in: query
          schema: {type: number, minimum: 0.5, maximum: 360, default: 15}
        - name: theta_max
          in: query
          schema: {type: number, minimum: 0, maximum: 90, default: 75}
      responses:
        '304': {description: 'If-None-Match matched the ETag.'}
        '200':
          description: The table.
          content:
            text/csv:
              schema: {type: string}
            application/json:
              schema: {$ref: '#/components/schemas/TableDocument'}
            application/octet-stream:
              schema: {type: string, format: binary}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/RenderBusy'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/export:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: exportFit
      summary: The fit for renderers (the bytes `brdfmap export --to NAME` writes)
      description: |
        `mitsuba` (Mitsuba 3 `<bsdf>`), `pbrt` (pbrt-v4 `MakeNamedMaterial`) and `materialx`
        (a `standard_surface` document) hold an anisotropic GGX + Lambert stand-in fitted to the
        reconstruction; the file's comments state its relRMS against the reconstruction and the
        tangent rotation to apply. `merl` is the reconstruction as a MERL `.binary` table
        (34,992,012 bytes; an anisotropic fit as its average over phi_h). `albedo` is the
        directional albedo E(theta_i) per channel as CSV, with the white-furnace check in its
        comments. `brdf-explorer` is a BRDF Explorer `.brdf` file (`text/plain`) whose GLSL
        `BRDF(L, V, N, X, Y)` evaluates the fitted model itself: the Student-t profile as a
        formula, mixture profiles and the shadowing table g as constant arrays interpolated as
        the service interpolates them. `rgl` is the fitted model as an RGL tensor file
        (`.bsdf`, `application/octet-stream`) for Mitsuba 3's `measured` plugin in an RGB
        variant, `rgl-spectral` the same as a spectral file for pbrt-v4's `measured` material
        and Mitsuba's spectral variants (docs/exports.md, "RGL tensor file"). The same notes, joined by `; `, are in
        the `X-Export-Notes` header.
      parameters:
        - name: to
          in: query
          required: true
          schema: {type: string, enum: [mitsuba, pbrt, materialx, merl, albedo, brdf-explorer, rgl, rgl-spectral]}
      responses:
        '200':
          description: The export.
          headers:
            X-Export-Notes:
              description: What the export approximates and how well (relRMS, averaging, furnace).
              schema: {type: string}
          content:
            application/xml:
              schema: {type: string}
            text/plain:
              schema: {type: string}
            text/csv:
              schema: {type: string}
            application/octet-stream:
              schema: {type: string, format: binary}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/RenderBusy'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/evaluate:
    parameters:
      - $ref: '#/components/parameters/FitId'
    post:
      tags: [results]
      operationId: evaluateFit
      summary: Evaluate the fitted BRDF at given directions
      description: |
        `text/csv` in: header `theta_i,phi_i,theta_o,phi_o` (degrees), one direction pair per
        row (further columns, such as a table's `r,g,b`, are ignored); `text/csv` out: the four
        angles with `r,g,b` appended. `application/json` in:
        `{"directions": [[theta_i, phi_i, theta_o, phi_o], ...]}`; out: `{"values": [[r, g, b], ...]}`.
        The answer has the body's media type. At most 1,000,000 rows.
      parameters:
        - name: read
          in: query
          description: |
            `material` (the default): the fitted material, what renders and exports show;
            `measured`: what the instrument reads of it, the fit document's `measured_response`
            (the sample's tilt, the spot) applied, as `brdfmap eval --as-measured`. A fit without
            a response gives the same values either way.
          schema: {type: string, enum: [material, measured], default: material}
      requestBody:
        required: true
        content:
          text/csv:
            schema: {type: string}
            example: |
              theta_i,phi_i,theta_o,phi_o
              30,0,30,180
          application/json:
            schema:
              type: object
              required: [directions]
              properties:
                directions:
                  type: array
                  items:
                    type: array
                    minItems: 4
                    maxItems: 4
                    items: {type: number}
      responses:
        '200':
          description: The values.
          content:
            text/csv:
              schema: {type: string}
            application/json:
              schema:
                type: object
                required: [values]
                properties:
                  values:
                    type: array
                    items:
                      type: array
                      minItems: 3
                      maxItems: 3
                      items: {type: number}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/StoreUnavailable'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/preview.png:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: getPreviewPng
      summary: Sphere preview, 8-bit PNG (tone-mapped)
      parameters:
        - $ref: '#/components/parameters/Light'
        - $ref: '#/components/parameters/Size'
        - $ref: '#/components/parameters/Tangent'
        - $ref: '#/components/parameters/Source'
        - $ref: '#/components/parameters/MeasuredInterp'
        - $ref: '#/components/parameters/IncidenceInterp'
        - $ref: '#/components/parameters/Exposure'
      responses:
        '304': {description: 'If-None-Match matched the ETag.'}
        '200':
          description: The image. The same query gives the same bytes (renders are cached).
          content:
            image/png:
              schema: {type: string, format: binary}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/RenderBusy'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/preview.exr:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: getPreviewExr
      summary: Sphere preview, linear radiance as OpenEXR (half float RGB)
      parameters:
        - $ref: '#/components/parameters/Light'
        - $ref: '#/components/parameters/Size'
        - $ref: '#/components/parameters/Tangent'
        - $ref: '#/components/parameters/Source'
        - $ref: '#/components/parameters/MeasuredInterp'
        - $ref: '#/components/parameters/IncidenceInterp'
      responses:
        '304': {description: 'If-None-Match matched the ETag.'}
        '200':
          description: The image. The same query gives the same bytes.
          content:
            image/x-exr:
              schema: {type: string, format: binary}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/RenderBusy'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/plots/distribution.png:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: getDistributionPlot
      summary: Observed distribution d(theta_h, phi_h) beside the fitted density
      parameters:
        - $ref: '#/components/parameters/PlotSize'
      responses:
        '304': {description: 'If-None-Match matched the ETag.'}
        '200':
          description: The plot.
          content:
            image/png:
              schema: {type: string, format: binary}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/RenderBusy'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/model:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: getViewerModel
      summary: The fitted model as tables a client evaluates without quadrature (the viewer's shader)
      description: |
        Per lobe the density sampled finely, <h.n> and g(k) at the shadowing table's nodes;
        with them f = rho_d/pi + p(h) <h.n> F(k1.h) / (4 g(k1) g(k2)) per channel (F = r0 +
        rise (1 - k1.h)^n, n = fresnel_exponent) is reproduced by interpolation alone (the viewer's WebGL frames
        match the server's previews to the 8-bit level). Cached like the previews (ETag).
      responses:
        '304': {description: 'If-None-Match matched the ETag.'}
        '200':
          description: The model tables.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ViewerModel'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/StoreUnavailable'}
        default: {$ref: '#/components/responses/Problem'}

  /v1/fits/{id}/plots/slices.png:
    parameters:
      - $ref: '#/components/parameters/FitId'
    get:
      tags: [results]
      operationId: getSlicesPlot
      summary: d and f along theta_h (phi_h = 0, 90 deg) and along phi_h (theta_h = 10, 30 deg)
      parameters:
        - $ref: '#/components/parameters/PlotSize'
      responses:
        '304': {description: 'If-None-Match matched the ETag.'}
        '200':
          description: The plot.
          content:
            image/png:
              schema: {type: string, format: binary}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '503': {$ref: '#/components/responses/RenderBusy'}
        default: {$ref: '#/components/responses/Problem'}

  /:
    get:
      tags: [viewer]
      operationId: getViewer
      summary: The web viewer (one self-contained HTML page; no token needed)
      description: |
        An HTML page with its CSS and JavaScript inlined (no other resource, no other site):
        the list of fits, uploads by file picker or drag and drop, the progress of a running
        fit, the measured and fitted server previews under a chosen light and exposure, the
        fitted model relit live in WebGL 2 from `/v1/fits/{id}/model`, the plots and downloads.
        The page holds no data: when the service has a token the page asks for it, keeps it in
        the browser session (sessionStorage) and sends it as `Authorization: Bearer TOKEN` with
        every API call, never in a URL. Sent with a `Content-Security-Policy` that allows this
        origin only.
      security: [{}]
      responses:
        '200':
          description: The page.
          headers:
            Content-Security-Policy:
              schema: {type: string}
          content:
            text/html:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadRequest'}

  /livez:
    get:
      tags: [probes]
      operationId: livez
      summary: The process answers (no token needed)
      security: [{}]
      responses:
        '200':
          description: Alive.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Probe'}

  /readyz:
    get:
      tags: [probes]
      operationId: readyz
      summary: Ready to accept fits (no token needed)
      description: 503 while starting, while stopping, or when the data directory is not writable.
      security: [{}]
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Probe'}
        '503': {$ref: '#/components/responses/Problem'}

  /metrics:
    get:
      tags: [probes]
      operationId: metrics
      summary: Prometheus text exposition
      description: |
        `brdfmap_http_requests_total{route,method,status}`, `brdfmap_fit_duration_seconds`
        (histogram), `brdfmap_queue_depth`, `brdfmap_fits_running`,
        `brdfmap_fits_total{outcome}`, `brdfmap_jobs_stored`, `brdfmap_render_cache_bytes`,
        `brdfmap_render_slots_in_use`, `brdfmap_render_slots_waiting`,
        `brdfmap_renders_shared_total` (previews, plots and tables answered with another
        request's render of the same bytes), `brdfmap_exports_shared_total` (exports answered
        with the same export made for another request), `brdfmap_exports_waiting` (export
        requests waiting for it now), `brdfmap_upload_slots_in_use` (uploads being parsed on the
        upload lane), `brdfmap_upload_slots_waiting` (uploads waiting for a parse slot).
      responses:
        '200':
          description: Metrics.
          content:
            text/plain:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}

  /openapi.yaml:
    get:
      tags: [probes]
      operationId: openapi
      summary: This API description
      description: |
        The `api/openapi.yaml` the service was built with, byte for byte. Needs the token when
        one is configured.
      responses:
        '200':
          description: The OpenAPI document.
          content:
            application/yaml:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}

components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Set with `--token-file` or `BRDFMAP_TOKEN`; off when neither is given.

  parameters:
    FitId:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: '^[0-9a-f]{16}$'}
    Light:
      name: light
      in: query
      description: |
        `THETA,PHI[,R,G,B[,OMEGA]]`: a directional light at (theta, phi) degrees with RGB
        radiance (default pi,pi,pi, as on the command line: a white Lambertian lit head-on shows 1) and solid angle OMEGA (default 1). Repeat for more lights (at
        most the server's --max-lights). Default: one white light at the view direction, `0,0`.
      style: form
      explode: true
      schema:
        type: array
        items: {type: string}
        default: ['0,0']
    Size:
      name: size
      in: query
      description: Image width and height in pixels, at most the server's --max-preview-px.
      schema: {type: integer, minimum: 8, default: 256}
    PlotSize:
      name: size
      in: query
      description: Width of one plot panel in pixels (height 2/3 of it), at most the server's --max-preview-px.
      schema: {type: integer, minimum: 64, default: 512}
    Tangent:
      name: tangent
      in: query
      description: Angle of the tangent field (degrees) in the image plane; turns anisotropic highlights.
      schema: {type: number, default: 0}
    Source:
      name: source
      in: query
      description: |
        `fitted` renders the fit (eq. 23 with cos theta_i), `measured` the uploaded table through
        its multilinear interpolator (holes where it has no data; the table must be gridded),
        `compare` a sheet measured | fitted | difference.
      schema: {type: string, enum: [measured, fitted, compare], default: fitted}
    MeasuredInterp:
      name: measured_interp
      in: query
      description: |
        With source=measured or compare (400 with source=fitted): what a missing grid corner of the
        measured table does. `strict` leaves a hole wherever a weighted corner is missing (dropouts
        show), `renormalize` blends the corners that exist, `nearest` takes the heaviest corner
        that exists (the CLI's `render --measured-interp`).
      schema: {type: string, enum: [strict, renormalize, nearest], default: strict}
    IncidenceInterp:
      name: incidence_interp
      in: query
      description: |
        Added later. With source=measured or compare (400 with source=fitted): how the measured
        table is read between its incidences. `linear` (in theta_i like every axis) splits a
        highlight that lies between a goniometer's few incidences; `mirror` reads each bracketing
        incidence at the query's offset from its mirror direction and blends them geometrically,
        so the highlight stays one (the CLI's `render --incidence-interp`).
      schema: {type: string, enum: [linear, mirror], default: linear}
    Exposure:
      name: exposure
      in: query
      description: Exposure in stops applied before sRGB encoding.
      schema: {type: number, default: 0}

  responses:
    Problem:
      description: An RFC 9457 problem.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    BadRequest:
      description: A malformed table (the detail names the line or offset and the expected form), an unknown or invalid query parameter.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unauthorized:
      description: A token is configured and the request has no or a wrong bearer token.
      headers:
        WWW-Authenticate:
          schema: {type: string, example: Bearer realm="brdfmapd"}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    NotFound:
      description: No fit with this id (or an unknown path).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    NotReady:
      description: The fit has not succeeded (yet); the detail gives its status.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    TooLarge:
      description: The body exceeds --max-upload-bytes (checked from Content-Length before reading, and while reading).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    RenderBusy:
      description: >-
        Every render slot (--render-slots), or every slot for large responses, stayed busy for
        --render-wait seconds (or was busy, with --render-wait 0), or (with --store postgres)
        the database did not answer within
        about a second; retry after Retry-After seconds.
      headers:
        Retry-After: {schema: {type: integer}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    StoreUnavailable:
      description: >-
        With --store postgres: the database cannot be reached just now (docs/scale-out.md); retry
        after Retry-After seconds. The embedded store never answers this.
      headers:
        Retry-After: {schema: {type: integer}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Busy:
      description: >-
        The fit queue is full, the service is stopping, every upload parse slot
        (--render-slots) stayed busy for --render-wait seconds (or was busy, with
        --render-wait 0) (`busy`), or (with --store
        postgres) the database cannot be reached; nothing was stored; retry after the given
        seconds.
      headers:
        Retry-After:
          schema: {type: integer, example: 5}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}

  schemas:
    ViewerModel:
      type: object
      description: |
        The fitted model for client-side evaluation (schema `brdfmap.viewer-model/1`).
        Directions are in the local frame (normal +z, tangent +x), angles radians.
      required: [schema, rho_d, fresnel_r0, fresnel_rise, lobes]
      properties:
        schema: {type: string, enum: [brdfmap.viewer-model/1]}
        rho_d: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        fresnel_r0: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        fresnel_rise: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        fresnel_exponent: {type: number, description: 'The exponent n of the rise (1 - k1.h)^n: 5 or 1.'}
        body:
          type: object
          description: 'The body reflection: the diffuse rho_d / pi times 1 (lambert), (1 - grazing (1 - cos theta_i)^5) (1 - grazing (1 - cos theta_o)^5) (coated) or 1 - grazing (1 - cos theta_i) (1 - cos theta_o) (shadowed).'
          required: [kind, grazing]
          properties:
            kind: {type: string, enum: [lambert, coated, shadowed]}
            grazing: {type: number, minimum: 0, maximum: 1}
        lobes:
          type: array
          description: One lobe shared by the channels, or three (one per channel).
          minItems: 1
          maxItems: 3
          items:
            type: object
            required: [form, rho_s, phi0, alpha_x, alpha_y, mean_cosine, min_half_vector_z, density, shadowing]
            properties:
              form: {type: string, enum: [elliptical, disk, separable, slope]}
              rho_s: {type: number}
              phi0: {type: number, description: Rotation of the lobe's axes (radians).}
              alpha_x: {type: number}
              alpha_y: {type: number}
              mean_cosine: {type: number, description: '<h.n> (eq. 2).'}
              min_half_vector_z: {type: number, description: p is 0 where h.z is below this.}
              density:
                type: object
                description: |
                  `profile` (elliptical form): u at zeta_j = j / (samples - 1), linear between;
                  p = rho_s u(zeta) / (pi a_x a_y (1 + s)^(3/2) cos^4 theta_h) with
                  s = (x/a_x)^2 + (y/a_y)^2 over the slopes x, y = tan theta_h (cos, sin)(phi_h - phi0)
                  and zeta = sqrt(1 - (1 + s)^(-1/2)).
                  `product` (other forms): p = rho_s u(a) v(b) (slope: / cos^3 theta_h) over
                  `coordinates` angles (theta_h, phi_h), disk (sin theta_h (cos, sin)(phi_h - phi0))
                  or slope (tan theta_h (cos, sin)(phi_h - phi0)); each factor at
                  lo + (hi - lo) j / (samples - 1), 0 outside [lo, hi] unless period > 0 (wrapped).
                required: [kind, samples]
                properties:
                  kind: {type: string, enum: [profile, product]}
                  samples: {type: integer, minimum: 2}
                  values: {type: array, items: {type: number}}
                  coordinates: {type: string, enum: [angles, disk, slope]}
                  u: {$ref: '#/components/schemas/ViewerFactor'}
                  v: {$ref: '#/components/schemas/ViewerFactor'}
              shadowing:
                type: object
                description: |
                  g(k) (eq. 4) at theta_i = pi/2 (1 - (1 - i / (theta_nodes - 1))^2) and
                  phi_j = 2 pi j / phi_nodes, row-major in theta; bilinear (periodic in phi),
                  never below `floor`.
                required: [theta_nodes, phi_nodes, floor, values]
                properties:
                  theta_nodes: {type: integer}
                  phi_nodes: {type: integer}
                  floor: {type: number}
                  values: {type: array, items: {type: number}}
    ViewerFactor:
      type: object
      required: [lo, hi, period, values]
      properties:
        lo: {type: number}
        hi: {type: number}
        period: {type: number}
        values: {type: array, items: {type: number}}
    Problem:
      type: object
      description: RFC 9457 problem details.
      required: [type, title, status, detail]
      properties:
        type: {type: string, description: 'A URI; "about:blank" or "/problems/NAME"', example: /problems/bad-table}
        title: {type: string, example: Bad Request}
        status: {type: integer, example: 400}
        detail: {type: string, example: 'upload, line 3: expected 7 comma-separated numbers'}
        instance: {type: string, description: The request path.}
        request_id: {type: string}

    FitStatus:
      type: string
      enum: [queued, running, succeeded, failed, cancelled]

    Fit:
      type: object
      required: [id, status, created_at, options, links]
      properties:
        id: {type: string, example: 3f2a9c0d4b5e6f71}
        status: {$ref: '#/components/schemas/FitStatus'}
        source:
          type: object
          properties:
            name: {type: string}
            format: {type: string}
            encoding: {type: string}
            bytes: {type: integer}
            content_type: {type: string}
        options:
          type: object
          description: The fit options as given in the query (strings), validated.
          additionalProperties: {type: string}
        created_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time}
        finished_at: {type: string, format: date-time}
        duration_seconds: {type: number}
        attempts: {type: integer, description: 'Runs started, counting restarts.'}
        progress:
          type: object
          description: Present while running.
          required: [stage, iteration, objective]
          properties:
            stage: {type: string, example: em, description: 'starting, diffuse, binning, closed_form, em, ggx_refinement, noise_refit or done.'}
            outer_iteration: {type: integer}
            iteration: {type: integer}
            objective: {type: number, nullable: true, description: 'The MAP objective in em, the previous iteration''s weighted squared error in closed_form, the unweighted GGX fit''s weighted squared error in noise_refit; null in a stage without one.'}
            fraction: {type: number}
        error:
          type: string
          description: Why the fit failed (status failed) or was cancelled.
        result:
          $ref: '#/components/schemas/FitDocument'
        links:
          type: object
          additionalProperties: {type: string}

    FitDocument:
      type: object
      description: |
        When succeeded (and for a failed fit's diagnostics), the same document as the CLI's
        fit.json (schema `brdfmap.fit/1`, README section fit). Fields marked "added later" are
        absent from results stored by older versions of the service; readers then take the
        stated defaults.
      required: [schema, parameters, options, diagnostics]
      additionalProperties: false
      properties:
        schema: {type: string, enum: [brdfmap.fit/1]}
        parameters: {$ref: '#/components/schemas/FitParameters'}
        measured_response:
          type: object
          description: 'Added later. How the instrument read the material, not part of it (docs/method.md "The measured response"): the sample''s tilt (its normal (tilt_x, tilt_y, ...) in the instrument''s frame) and the peak seen through a Gaussian spot of standard deviation disk_sigma in the projected disk (sin theta cos phi, sin theta sin phi); zeros (the values taken when absent) read the values as the material''s. Renders, previews and exports ignore it; `brdfmap eval --as-measured` applies it.'
          required: [disk_sigma]
          additionalProperties: false
          properties:
            disk_sigma: {type: number, minimum: 0, maximum: 0.1, description: 'The spot''s standard deviation: projected-disk units for the disk chart, radians for the sphere chart.'}
            chart: {type: string, enum: [disk, sphere], description: 'Where the spot has one size: the projected disk (a lens-imaging instrument) or the sphere of directions (a goniometer''s detector cone); disk when absent.'}
            tilt_x: {type: number, minimum: -0.02, maximum: 0.02, description: 'The sample normal''s x in the instrument''s frame (a sample mounted slightly off the axis); 0 when absent.'}
            tilt_y: {type: number, minimum: -0.02, maximum: 0.02, description: 'Its y; 0 when absent.'}
            distortion: {type: number, minimum: -0.1, maximum: 0.1, description: 'Added later. The radial distortion kappa of a lens-imaging instrument: the detector point recorded as the outgoing direction of projected-disk radius r = sin theta receives the light of radius r (1 - kappa r^4), same azimuth (a Light Tec Mini-Diff is read through its calibration, 0.019, unless the rows ask for another); 0 when absent.'}
        options: {$ref: '#/components/schemas/FitOptions'}
        diagnostics: {$ref: '#/components/schemas/FitDiagnostics'}

    FitParameters:
      type: object
      description: 'The fitted BRDF: f = rho_d / pi + the specular lobe, per channel (docs/method.md eq. 1).'
      required: [rho_d, fresnel_r0, lobes]
      additionalProperties: false
      properties:
        rho_d:
          type: array
          description: Diffuse albedo per channel (r, g, b).
          minItems: 3
          maxItems: 3
          items: {type: number}
        fresnel_r0:
          type: array
          description: 'Specular amplitude at normal incidence per channel (r, g, b): F_c(c) = fresnel_r0[c] + fresnel_rise[c] (1 - c)^n, c = k1.h, n = fresnel_exponent.'
          minItems: 3
          maxItems: 3
          items: {type: number}
        fresnel_rise:
          type: array
          description: 'Added later. The (1 - c)^n coefficient of F per channel (r, g, b); Schlick''s form is 1 - fresnel_r0, the value taken when absent.'
          minItems: 3
          maxItems: 3
          items: {type: number}
        fresnel_exponent:
          type: number
          minimum: 0.5
          maximum: 10
          description: 'Added later. The exponent n of the rise (1 - c)^n: 5 (Schlick''s, the value taken when absent) or 1 (linear); the fitter writes one of these two, a file may hold any n in [0.5, 10].'
        body:
          type: object
          description: 'Added later. The body reflection: lambert (rho_d / pi; taken when absent) or coated (rho_d / pi T(cos theta_i) T(cos theta_o), T(c) = 1 - grazing (1 - c)^5: a clear coat''s Fresnel transmission at both ends, normalised to 1 at normal incidence) or shadowed (rho_d / pi (1 - grazing (1 - cos theta_i) (1 - cos theta_o)): falls only where both directions are grazing; added later).'
          required: [kind, grazing]
          additionalProperties: false
          properties:
            kind: {type: string, enum: [lambert, coated, shadowed]}
            grazing: {type: number, minimum: 0, maximum: 1, description: 's of the coated or shadowed term; 0 for lambert.'}
        lobes:
          type: array
          description: One density shared by all channels, or three (one per channel).
          minItems: 1
          maxItems: 3
          items: {$ref: '#/components/schemas/DensityLobe'}

    DensityLobe:
      type: object
      description: One microfacet density p(h) (docs/fitting.md, density forms).
      required: [form, rho_s, phi0, u, v]
      additionalProperties: false
      properties:
        form: {type: string, enum: [elliptical, disk, separable, slope]}
        rho_s: {type: number, minimum: 0}
        phi0: {type: number, description: 'Rotation of the density axes about the normal, radians (unused by separable).'}
        alpha_x: {type: number, description: 'Added later. elliptical: slope scale along the rotated x axis (1 when absent).'}
        alpha_y: {type: number, description: 'Added later. elliptical: slope scale along the rotated y axis (1 when absent).'}
        profile: {type: string, enum: [mixture, student-t], description: 'Added later. elliptical: the profile u is the mixture u (mixture; when absent) or the closed form (1 + s)^(3/2) (1 + profile_beta s / profile_nu)^-(profile_nu + 1) (student-t; u then unused).'}
        profile_beta: {type: number, minimum: 0, exclusiveMinimum: true, description: 'Added later. elliptical student-t: scale of s (1 when absent).'}
        profile_nu: {type: number, minimum: 0, exclusiveMinimum: true, description: 'Added later. elliptical student-t: tail index, 1 = GGX, large = Beckmann (1 when absent).'}
        u: {$ref: '#/components/schemas/Mixture'}
        v: {$ref: '#/components/schemas/Mixture'}

    Mixture:
      type: object
      description: 'A constrained Gaussian mixture: component k (1-based) has mean offset + spacing k and standard deviation spacing.'
      required: [weights, offset, spacing, period]
      additionalProperties: false
      properties:
        weights:
          type: array
          description: Component weights, >= 0, summing to 1.
          minItems: 1
          items: {type: number, minimum: 0}
        offset: {type: number}
        spacing: {type: number}
        period: {type: number, minimum: 0, description: '> 0 for a wrapped (periodic) mixture, radians; 0 otherwise.'}

    FitOptions:
      type: object
      description: |
        The options the fit actually used (preset values resolved); the keys and values of the
        createFit query parameters, as JSON types (phi_period in degrees). A property added
        after the first layout may be absent from documents written before it existed; its
        `default` is then the value they stand for (what those versions fitted).
      required: [quality, M, N, missing, prior_weight, rs, density, phi_period, per_channel,
                 printed_appendix_update, theta_bins, phi_bins, max_outer_iterations,
                 max_inner_iterations, tolerance]
      additionalProperties: false
      properties:
        quality: {type: string, enum: [draft, standard, high]}
        M: {type: integer, minimum: 0, maximum: 256}
        N: {type: integer, minimum: 0, maximum: 256}
        missing: {type: string, enum: [prior, em, both]}
        prior_weight: {type: number, minimum: 0, maximum: 1000}
        rs: {type: string, enum: [metal, dielectric, auto]}
        density: {type: string, enum: [elliptical, disk, separable, slope]}
        amplitude: {type: string, enum: [free, bounded, schlick], default: schlick, description: Added later.}
        rise_exponent: {type: string, enum: [auto, '5', '1'], default: '5', description: Added later.}
        isotropy: {type: string, enum: [auto, isotropic, anisotropic], default: anisotropic, description: 'Added later; older versions always fitted the azimuthal shape.'}
        profile: {type: string, enum: [auto, student-t, mixture], default: mixture, description: Added later.}
        tail_index: {type: string, enum: [auto, ggx, free], default: free, description: 'Added later; older versions kept the closed form''s own nu.'}
        noise_weighting: {type: string, enum: [auto, 'off'], default: 'off', description: 'Added later; older versions weighted by cos^2 theta_i alone.'}
        log_ratio_stage: {type: string, enum: [soft-l1, huber, cauchy, squared, 'off'], default: 'off', description: 'Added later; older versions had no log-ratio stage.'}
        body: {type: string, enum: [auto, lambert, coated, shadowed], default: lambert, description: 'Added later; shadowed later still.'}
        rise: {type: string, enum: [auto, neutral, shared, per-channel], default: per-channel, description: 'Added later; older versions fitted a rise per channel.'}
        instrument_artifacts: {type: string, enum: [exclude, keep], default: keep, description: 'Added later; older versions fitted every sample.'}
        measured_response: {type: string, enum: [auto, 'on', 'off'], default: 'off', description: 'Added later; older versions read the values as the material''s.'}
        lens: {type: string, enum: [auto, fit, recorded], default: recorded, description: 'Added later; older versions read the recorded directions as they are.'}
        phi_period: {type: number, minimum: 0, exclusiveMinimum: true, maximum: 360}
        per_channel: {type: boolean}
        printed_appendix_update: {type: boolean}
        theta_bins: {type: integer, minimum: 0, maximum: 2048}
        phi_bins: {type: integer, minimum: 0, maximum: 2048}
        max_outer_iterations: {type: integer, minimum: 0, maximum: 1000}
        max_inner_iterations: {type: integer, minimum: 0, maximum: 100000}
        tolerance: {type: number, minimum: 0, maximum: 1, exclusiveMaximum: true}

    FitDiagnostics:
      type: object
      required: [status, reason, outer_iterations, inner_iterations, objective_trace,
                 timings_seconds, notes, observed_samples, missing_samples]
      additionalProperties: false
      properties:
        status: {type: string, enum: [converged, iteration_cap, failed], description: 'iteration_cap: the outer cap (or, for a kept GGX lobe, the GGX refinement''s iteration limit) stopped the fit; the result is usable (see quality.still_moving).'}
        reason: {type: string, description: Why it failed or stopped; empty when converged.}
        outer_iterations: {type: integer, minimum: 0}
        inner_iterations: {type: integer, minimum: 0}
        objective_trace:
          type: array
          description: The MAP objective after each inner iteration, all outer iterations concatenated.
          items: {type: number}
        timings_seconds:
          type: object
          description: Seconds per stage (diffuse, binning, em, shadowing, fresnel, total, ...).
          additionalProperties: {type: number}
        notes:
          type: array
          items: {type: string}
        observed_samples: {type: integer, minimum: 0}
        missing_samples: {type: integer, minimum: 0}
        isotropic: {type: boolean, description: 'Added later. Whether the fitted density is rotation invariant about the normal (false when absent).'}
        isotropy_reason: {type: string, description: Added later. Why the density is (an)isotropic.}
        profile_reason: {type: string, description: 'Added later. elliptical: which profile was kept and why (with both observed relative RMS under profile auto).'}
        tail_reason: {type: string, description: 'Added later. Closed-form profile: whether the lobe was refined as GGX (nu = 1) or kept its own nu, and why (both weighted squared errors under tail_index auto); empty when the result is a mixture, also when profile auto tried and discarded a closed form.'}
        amplitude_reason: {type: string, description: 'Added later. How the amplitude''s rise was fitted: free per channel, or tied across channels (fresnel_rise[c] = r (1 - fresnel_r0[c]), closed-form profile) with both errors.'}
        amplitude_exceeds_bound: {type: boolean, description: 'Added later. Some channel''s amplitude lets F exceed 1 (fresnel_r0 > 1 or fresnel_r0 + fresnel_rise > 1); always false with amplitude bounded or schlick.'}
        noise:
          type: object
          description: 'Added later. The measurement noise var = additive_sigma^2 + (relative_sigma f)^2 estimated from the kept GGX refinement''s residuals (docs/method.md 2.5.3); all false and 0 when absent or not estimated (also for a mixture kept over a closed form under profile auto).'
          required: [estimated, weighted, additive_sigma, relative_sigma]
          additionalProperties: false
          properties:
            estimated: {type: boolean, description: 'The model was estimated: a GGX lobe was kept, its residuals are above rounding and noise_weighting is auto.'}
            weighted: {type: boolean, description: 'The lobe was refitted with each sample''s weight cos^2 theta_i over its variance; the parameters are that fit.'}
            additive_sigma: {type: number, minimum: 0, description: 'sigma_a, 1/sr.'}
            relative_sigma: {type: number, minimum: 0, description: 'sigma_r, a fraction of the value.'}
        quality: {$ref: '#/components/schemas/FitQuality'}
        log_ratio:
          type: object
          description: 'Added later. The robust log-ratio stage: whether it ran and was kept, the held-out log-ratio RMS it was decided by, and the values its loss down-weights under the kept model (how many, per channel, the 15-degree theta_i x theta_o cell holding most).'
          required: [ran, taken, reason, current_holdout_log, candidate_holdout_log, lambert_holdout_log,
                     coated_holdout_log, body, converged, down_weighted]
          additionalProperties: false
          properties:
            ran: {type: boolean}
            taken: {type: boolean}
            reason: {type: string}
            current_holdout_log: {type: number, minimum: 0}
            candidate_holdout_log: {type: number, minimum: 0}
            lambert_holdout_log: {type: number, minimum: 0}
            coated_holdout_log: {type: number, minimum: 0}
            shadowed_holdout_log: {type: number, minimum: 0, description: 'Added later. The shadowed body''s held-out log-ratio RMS; 0 when it was not fitted. Absent in older documents.'}
            profile_holdout_log: {type: number, minimum: 0, description: 'Added later. The semi-parametric profile candidate''s held-out log-ratio RMS; 0 when it was not fitted. Absent in older documents.'}
            body: {type: string, enum: [lambert, coated, shadowed]}
            response_trials:
              type: array
              description: 'Added later. Each trial spot size of the measured response and the held-out log-ratio RMS of the GGX candidate read through it (on the screening''s thinned rows); empty when none was tried. Absent in older documents.'
              items:
                type: object
                required: [disk_sigma, holdout_log]
                additionalProperties: false
                properties:
                  disk_sigma: {type: number, minimum: 0}
                  holdout_log: {type: number, minimum: 0}
                  chart: {type: string, enum: [disk, sphere]}
            tilt_holdout_log: {type: number, minimum: 0, description: 'Added later. The GGX candidate with the sample''s tilt fitted: its held-out log-ratio RMS; 0 when not fitted. Absent in older documents.'}
            distortion_trials:
              type: array
              description: 'Added later. Each trial lens distortion kappa and the held-out log-ratio RMS of the GGX candidate whose recorded directions were corrected by it (on the screening''s thinned rows; the first is the distortion the candidate already read through); empty when none was tried (only a lens-imaging instrument''s rows are). Absent in older documents.'
              items:
                type: object
                required: [distortion, holdout_log]
                additionalProperties: false
                properties:
                  distortion: {type: number}
                  holdout_log: {type: number, minimum: 0}
            distortion_holdout_log: {type: number, minimum: 0, description: 'Added later. The best trial distortion refitted on every training row: its held-out log-ratio RMS; 0 when not fitted. Absent in older documents.'}
            neutral_amplitude: {type: boolean, description: 'Added later. The candidates carry one amplitude F for every channel (a dielectric''s uncoloured highlight) rather than F(0) per channel. Absent in older documents (false).'}
            neutral_screen_log: {type: number, minimum: 0, description: 'Added later. Under rise auto: the screening candidate''s held-out log-ratio RMS with one amplitude for every channel; 0 when not compared.'}
            coloured_screen_log: {type: number, minimum: 0, description: 'Added later. Under rise auto: the same with F(0) per channel; 0 when not compared.'}
            converged: {type: boolean}
            down_weighted:
              type: object
              required: [values, compared, per_channel, threshold, theta_i_min_deg, theta_i_max_deg,
                         theta_o_min_deg, theta_o_max_deg, in_region]
              additionalProperties: false
              properties:
                values: {type: integer, minimum: 0, description: '(sample, channel) values whose robust weight is below 0.5.'}
                compared: {type: integer, minimum: 0}
                per_channel:
                  type: object
                  required: [r, g, b]
                  additionalProperties: false
                  properties:
                    r: {type: integer, minimum: 0}
                    g: {type: integer, minimum: 0}
                    b: {type: integer, minimum: 0}
                threshold: {type: number, minimum: 0, description: '|log ratio| beyond which a value is down-weighted.'}
                theta_i_min_deg: {type: number}
                theta_i_max_deg: {type: number}
                theta_o_min_deg: {type: number}
                theta_o_max_deg: {type: number}
                in_region: {type: integer, minimum: 0}
        verdict:
          type: object
          description: 'Added later. The checks a measurement''s fit must pass: the diffuse (no rho_d channel below a quarter of the measured floor), the amplitude bound (F <= 1) the log-ratio RMS on the fit''s own rows (within the noise floor 0.2) and the highlight (the brightest samples within 25 %, and its channels within 20 % of each other); line names every failed check in one line (empty when all pass).'
          required: [measured_floor, diffuse_lost, max_amplitude, amplitude_above_one, misses_rows, line]
          additionalProperties: false
          properties:
            measured_floor: {type: array, minItems: 3, maxItems: 3, items: {type: number}}
            diffuse_lost: {type: boolean}
            max_amplitude: {type: number}
            amplitude_above_one: {type: boolean}
            misses_rows: {type: boolean}
            highlight_missed: {type: boolean, description: 'Added later (absent in older documents). The median log ratio over the highlight exceeds 0.223 in magnitude (25 % too bright or 20 % too dim).'}
            highlight_tinted: {type: boolean, description: 'Added later (absent in older documents). The highlight''s channels'' median log ratios (highlight.channel_median_log_ratio) differ by more than 0.182: between its brightest and dimmest channel the fitted highlight is more than 20 % off the measured colour (a white clear-coat highlight rendered pink).'}
            highlight:
              type: object
              description: 'Added later (absent in older documents). The fit against the brightest 0.5 % of the observed samples (at least 20), by the mean of their channels.'
              required: [samples, median_log_ratio, rms_log_ratio, threshold, theta_i_min_deg, theta_i_max_deg]
              additionalProperties: false
              properties:
                samples: {type: integer, minimum: 0}
                median_log_ratio: {type: number, description: 'Median over them of the channels'' mean ln((f + 1e-3)/(m + 1e-3)): below 0 the fitted highlight is too dim (the median: an artifact column among the brightest samples does not move it).'}
                channel_median_log_ratio: {type: array, minItems: 3, maxItems: 3, items: {type: number}, description: 'Added later (absent in older documents). Per channel (r, g, b), the median over them of ln((f_c + 1e-3)/(m_c + 1e-3)): the highlight''s colour as fitted against as measured.'}
                channel_peak_width_deg: {type: array, minItems: 3, maxItems: 3, items: {type: number, minimum: 0}, description: 'Added later (absent in older documents). Per channel (r, g, b), the measured peak''s RMS width about the mirror in degrees: the half vector''s angle from the normal weighted by the value above rho_d / pi, over the samples within 8 deg. A material''s peak has one shape at every wavelength; when these differ by more than 15 %, the verdict line says the instrument reads each wavelength through a spot of its own. Measured for a tinted highlight (highlight_tinted) only, 0 otherwise.'}
                rms_log_ratio: {type: number, minimum: 0}
                threshold: {type: number, description: 'The smallest measured value (channel mean, 1/sr) among them.'}
                theta_i_min_deg: {type: number}
                theta_i_max_deg: {type: number}
            dark:
              type: object
              description: 'Added later (absent in older documents). Samples that read dark in every channel (at most 1e-3 1/sr) where the fit, as the instrument reads it, predicts more than 0.05 1/sr in some channel: a detector or its arm in the beam''s path near grazing, a dropout. No reflectance model predicts them; the verdict line names them when they hold 5 % or more of the squared log ratio or the fit misses its rows. samples 0: none (the other fields 0).'
              required: [samples, share, log_ratio_rms_without, max_measured, predicted_min, predicted_max, theta_i_min_deg, theta_i_max_deg, theta_o_min_deg, theta_o_max_deg]
              additionalProperties: false
              properties:
                samples: {type: integer, minimum: 0}
                share: {type: number, minimum: 0, maximum: 1, description: 'Their part of the squared log ratio ln((f + 1e-3)/(m + 1e-3)) over every observed sample and channel.'}
                log_ratio_rms_without: {type: number, minimum: 0, description: 'The log-ratio RMS over the other observed samples.'}
                max_measured: {type: number, description: 'The largest value they read, 1/sr.'}
                predicted_min: {type: number, description: 'The smallest of the fit''s largest channel at them, 1/sr.'}
                predicted_max: {type: number}
                theta_i_min_deg: {type: number}
                theta_i_max_deg: {type: number}
                theta_o_min_deg: {type: number}
                theta_o_max_deg: {type: number}
            line: {type: string}

    FitQuality:
      type: object
      description: |
        Added later. How well the fitted BRDF reproduces the observed samples it was fitted to
        (observed, finite, both directions above the horizon): relative RMS of cosine-weighted
        values, sqrt(sum (f^ - f)^2 cos^2 theta_i / sum f^2 cos^2 theta_i), and RMS of
        log(1 + f^ cos theta_i) - log(1 + f cos theta_i), per channel and over all channels.
        Comparable across options and presets (the MAP objective is not). When absent (older
        results), not assessed.
      required: [assessed, samples, channels, rel_rms_cos, log_rms, worst_region,
                 last_relative_change, still_moving]
      additionalProperties: false
      properties:
        assessed: {type: boolean, description: 'False when no model was compared (a failed fit); the numbers are then 0.'}
        samples: {type: integer, minimum: 0, description: Observed samples compared.}
        channels:
          type: object
          required: [r, g, b]
          additionalProperties: false
          properties:
            r: {$ref: '#/components/schemas/ChannelQuality'}
            g: {$ref: '#/components/schemas/ChannelQuality'}
            b: {$ref: '#/components/schemas/ChannelQuality'}
        rel_rms_cos: {type: number, minimum: 0, description: Over all channels.}
        log_rms: {type: number, minimum: 0, description: Over all channels.}
        worst_region: {$ref: '#/components/schemas/ResidualRegion'}
        log_ratio_rms: {type: number, minimum: 0, description: 'Added later. RMS of ln((f^ + 1e-3) / (f + 1e-3)) over all channels: every direction counts alike, so a lost diffuse shows here (log_rms does not see it).'}
        worst_log_region:
          type: object
          description: 'Added later. The theta_i x theta_o cell (15 degrees) holding the largest share of the squared log ratio.'
          required: [theta_i_min_deg, theta_i_max_deg, theta_o_min_deg, theta_o_max_deg, share, log_ratio_rms, samples]
          additionalProperties: false
          properties:
            theta_i_min_deg: {type: number}
            theta_i_max_deg: {type: number}
            theta_o_min_deg: {type: number}
            theta_o_max_deg: {type: number}
            share: {type: number, minimum: 0, maximum: 1}
            log_ratio_rms: {type: number, minimum: 0}
            samples: {type: integer, minimum: 0}
        last_relative_change: {type: number, minimum: 0, description: 'Relative change of the predictions in the last outer iteration, or in the GGX refinement''s last iteration when its lobe was kept (diagnostics.tail_reason); compared with options.tolerance.'}
        still_moving: {type: boolean, description: 'last_relative_change was above the tolerance when the fit stopped: usable, but more outer iterations could change it.'}

    ChannelQuality:
      type: object
      required: [rel_rms_cos, log_rms]
      additionalProperties: false
      properties:
        rel_rms_cos: {type: number, minimum: 0}
        log_rms: {type: number, minimum: 0}
        log_ratio_rms: {type: number, minimum: 0, description: 'Added later. RMS of ln((f^ + 1e-3) / (f + 1e-3)).'}

    ResidualRegion:
      type: object
      description: |
        The theta_i x theta_o cell (15 degrees each way) holding the largest share of the
        squared cosine-weighted residual; all 0 (samples 0) when the residual is 0 everywhere.
      required: [theta_i_min_deg, theta_i_max_deg, theta_o_min_deg, theta_o_max_deg, share,
                 rel_rms_cos, samples]
      additionalProperties: false
      properties:
        theta_i_min_deg: {type: number, minimum: 0, maximum: 90}
        theta_i_max_deg: {type: number, minimum: 0, maximum: 90}
        theta_o_min_deg: {type: number, minimum: 0, maximum: 90}
        theta_o_max_deg: {type: number, minimum: 0, maximum: 90}
        share: {type: number, minimum: 0, maximum: 1, description: Fraction of the total squared residual inside the cell.}
        rel_rms_cos: {type: number, minimum: 0, description: Relative RMS inside the cell.}
        samples: {type: integer, minimum: 0}

    TableDocument:
      type: object
      required: [samples]
      properties:
        samples:
          type: array
          description: '[theta_i, phi_i, theta_o, phi_o, r, g, b] in degrees; null values mean missing.'
          items:
            type: array
            items: {type: number, nullable: true}
        metadata:
          type: object
          additionalProperties: true

    Probe:
      type: object
      required: [status]
      properties:
        status: {type: string, example: ok}
        version: {type: string}
        queue_depth: {type: integer}
