# The statistics of `hsc report --science`, in R, from an export (`hsc export`): the paper's
# comparisons (Welch, paired and Student t tests with Cohen's d and its noncentral-t interval),
# the participant-level analyses beside the trial-pooled ones, the PRA correlations, and the
# group x block mixed-design ANOVAs with Mauchly's test and the Greenhouse-Geisser and
# Huynh-Feldt corrections. Base R only (stats).
#
#   Rscript tools/science-report.R EXPORT_DIR [--values FILE]
#
# EXPORT_DIR holds trials.csv and participants.csv. The tables are printed; --values also writes
# every statistic as `pointer,value` rows, the pointer naming the same number in
# science-report.json (RFC 6901), so the two can be compared number by number (the test
# tests/app/cli/science_r_test.cpp does). The selections follow app/README.md, "Choices of the
# science report".

args <- commandArgs(trailingOnly = TRUE)
usage <- "usage: Rscript tools/science-report.R EXPORT_DIR [--values FILE]"
if (length(args) < 1 || args[1] %in% c("-h", "--help")) {
  cat(usage, "\n")
  quit(status = if (length(args) < 1) 1 else 0)
}
export_dir <- args[1]
values_path <- NULL
if (length(args) >= 2) {
  if (args[2] != "--values" || length(args) != 3) stop(usage, call. = FALSE)
  values_path <- args[3]
}

read_export <- function(name) {
  path <- file.path(export_dir, name)
  if (!file.exists(path)) {
    stop(path, " does not exist; expected the folder `hsc export` wrote", call. = FALSE)
  }
  read.csv(path, stringsAsFactors = FALSE, na.strings = "", check.names = FALSE)
}
all_trials <- read_export("trials.csv")
people <- read_export("participants.csv")
needed <- c("participant", "session", "session_id", "set", "trial", "attempt",
            "assistance", "shadow_criterion", "status", "success", "balance_time_s",
            "time_to_success_s", "rms_error", "ergodic_metric", "pra", "shadow_pra")
missing <- setdiff(needed, names(all_trials))
if (length(missing) > 0) {
  stop("trials.csv has no column ", paste(missing, collapse = ", "), call. = FALSE)
}
if (!("participant" %in% names(people))) stop("participants.csv has no column participant")
all_trials$set_number <- all_trials$set
all_trials$trial_number <- all_trials$trial

# The last complete attempt of each session, set and trial number; trials in session, set and
# trial order.
tr <- all_trials[all_trials$status == "complete", ]
tr$assistance[is.na(tr$assistance)] <- "none"
tr$shadow_criterion[is.na(tr$shadow_criterion)] <- ""
tr <- tr[order(tr$participant, tr$session_id, tr$set_number, tr$trial_number, -tr$attempt), ]
tr <- tr[!duplicated(tr[c("participant", "session_id", "set_number", "trial_number")]), ]
tr <- tr[order(tr$participant, tr$session, tr$set_number, tr$trial_number), ]
by_person <- lapply(people$participant, function(code) tr[tr$participant == code, ])
names(by_person) <- people$participant

measures <- c("balance_time_s", "time_to_success_s", "rms_error", "ergodic_metric")
measure_names <- c("Balance time (s)", "Time to success (s)", "RMS error", "Ergodic metric")

# ---- the values written with --values ----
out_ptr <- character(0)
out_val <- numeric(0)
put <- function(ptr, v) {
  if (length(v) == 1 && is.finite(v)) {
    out_ptr <<- c(out_ptr, ptr)
    out_val <<- c(out_val, as.numeric(v))
  }
}
put("/participants", nrow(people))
put("/trials", nrow(tr))

# ---- statistics ----
put_summary <- function(ptr, v) {
  put(paste0(ptr, "/n"), length(v))
  if (length(v) > 0) put(paste0(ptr, "/mean"), mean(v))
  if (length(v) > 1) put(paste0(ptr, "/sd"), sd(v))
}
# t.test, or NULL where the report has no test (too few values, constant data).
t_or_null <- function(...) tryCatch(t.test(...), error = function(e) NULL)
put_test <- function(ptr, tt) {
  if (is.null(tt)) return(invisible())
  put(paste0(ptr, "/t"), unname(tt$statistic))
  put(paste0(ptr, "/df"), unname(tt$parameter))
  put(paste0(ptr, "/p"), tt$p.value)
}
# The noncentral t's cumulative probability: pt, which ?pt documents as accurate for
# |ncp| <= 37.62 only; beyond (trial-pooled paired tests reach t = 36 on a full study), the
# definition P(T <= q) = E[pnorm(q sqrt(V/df) - ncp)], V ~ chi-squared(df), integrated.
pnt <- function(q, df, ncp) {
  if (abs(ncp) <= 37.62) return(pt(q, df, ncp))
  w <- 25 * sqrt(2 * df)
  integrate(function(v) pnorm(q * sqrt(v / df) - ncp) * dchisq(v, df), max(0, df - w), df + w,
            rel.tol = 1e-13, subdivisions = 2000L)$value
}
# The ncp at which the noncentral t puts tval at `prob`, as the report inverts it.
ncp_at <- function(tval, df, prob) {
  uniroot(function(x) pnt(tval, df, x) - prob, c(tval - 2, tval + 2), extendInt = "downX",
          tol = 1e-15, maxiter = 2000)$root
}
# Cohen's d of b - a over the pooled SD (independent) or d_z (paired), with the noncentral-t CI.
put_d <- function(ptr, b, a, paired) {
  tt <- if (paired) t_or_null(b, a, paired = TRUE) else t_or_null(b, a, var.equal = TRUE)
  if (is.null(tt)) return(invisible())
  tval <- unname(tt$statistic)
  df <- unname(tt$parameter)
  if (paired) {
    d <- mean(b - a) / sd(b - a)
    scale <- 1 / sqrt(length(b))
  } else {
    sp <- sqrt(((length(a) - 1) * var(a) + (length(b) - 1) * var(b)) / (length(a) + length(b) - 2))
    d <- (mean(b) - mean(a)) / sp
    scale <- sqrt(1 / length(a) + 1 / length(b))
  }
  put(paste0(ptr, "/d"), d)
  put(paste0(ptr, "/ci_low"), ncp_at(tval, df, 0.975) * scale)
  put(paste0(ptr, "/ci_high"), ncp_at(tval, df, 0.025) * scale)
}
fmt <- function(x) formatC(x, digits = 4, format = "g")

all_assisted <- function(x, a) nrow(x) > 0 && all(x$assistance == a)
sessions_of <- function(p) split(p, p$session)  # in session-number order
first_session <- function(p) p[p$session == min(p$session), ]

mig_role <- function(p) {
  if (nrow(p) == 0) return(NA)
  s <- first_session(p)
  set2 <- s[s$set_number == 2, ]
  if (nrow(set2) == 0 || !any(s$set_number == 3)) return(NA)
  if (all_assisted(set2, "mig")) return("training")
  if (all_assisted(set2, "none")) return("control")
  NA
}
ocip_role <- function(p) {
  s <- sessions_of(p)
  if (length(s) < 2) return(NA)
  if (!all_assisted(s[[2]], "none")) return(NA)
  if (all_assisted(s[[1]], "ocip")) return("trained")
  if (all_assisted(s[[1]], "none")) return("control")
  NA
}

# A two-group comparison table: success rate per participant, the measures per trial (pooled)
# and per participant mean. `trials_of` gives a participant's trials of the comparison.
two_groups <- function(key, title, roles, a_role, b_role, trials_of, test) {
  members <- names(roles)[!is.na(roles)]
  if (!any(roles[members] == a_role) || !any(roles[members] == b_role)) {
    cat("\n##", title, "\nNo data.\n")
    return(invisible())
  }
  paired <- FALSE
  run <- function(b, a) {
    if (test == "welch") t_or_null(b, a) else t_or_null(b, a, var.equal = TRUE)
  }
  rate <- list(a = numeric(0), b = numeric(0))
  pooled <- list(a = list(), b = list())
  means <- list(a = list(), b = list())
  for (code in members) {
    g <- if (roles[[code]] == b_role) "b" else "a"
    x <- trials_of(by_person[[code]])
    if (nrow(x) > 0) rate[[g]] <- c(rate[[g]], mean(x$success))
    for (m in measures) {
      v <- x[[m]][!is.na(x[[m]])]
      pooled[[g]][[m]] <- c(pooled[[g]][[m]], v)
      if (length(v) > 0) means[[g]][[m]] <- c(means[[g]][[m]], mean(v))
    }
  }
  rows <- data.frame()
  base <- paste0("/", key, "/rows/")
  put_summary(paste0(base, 0, "/a"), rate$a)
  put_summary(paste0(base, 0, "/b"), rate$b)
  put(paste0(base, 0, "/delta"), mean(rate$b) - mean(rate$a))
  tt <- run(rate$b, rate$a)
  put_test(paste0(base, 0, "/test"), tt)
  put_d(paste0(base, 0, "/effect_size"), rate$b, rate$a, paired)
  rows <- rbind(rows, data.frame(measure = "Success rate", unit = "participants",
                                 a = fmt(mean(rate$a)), b = fmt(mean(rate$b)),
                                 t = if (is.null(tt)) NA else fmt(tt$statistic),
                                 p = if (is.null(tt)) NA else fmt(tt$p.value)))
  for (i in seq_along(measures)) {
    m <- measures[i]
    ptr <- paste0(base, i)
    a <- pooled$a[[m]]
    b <- pooled$b[[m]]
    put_summary(paste0(ptr, "/a"), a)
    put_summary(paste0(ptr, "/b"), b)
    put(paste0(ptr, "/delta"), mean(b) - mean(a))
    tt <- run(b, a)
    put_test(paste0(ptr, "/test"), tt)
    put_d(paste0(ptr, "/effect_size"), b, a, paired)
    ma <- means$a[[m]]
    mb <- means$b[[m]]
    put_summary(paste0(ptr, "/participant_means/a"), ma)
    put_summary(paste0(ptr, "/participant_means/b"), mb)
    tp <- run(mb, ma)
    put_test(paste0(ptr, "/participant_means/test"), tp)
    put_d(paste0(ptr, "/participant_means/effect_size"), mb, ma, paired)
    rows <- rbind(rows, data.frame(measure = measure_names[i], unit = "trials (pooled)",
                                   a = fmt(mean(a)), b = fmt(mean(b)),
                                   t = if (is.null(tt)) NA else fmt(tt$statistic),
                                   p = if (is.null(tt)) NA else fmt(tt$p.value)))
    rows <- rbind(rows, data.frame(measure = measure_names[i], unit = "participant means",
                                   a = fmt(mean(ma)), b = fmt(mean(mb)),
                                   t = if (is.null(tp)) NA else fmt(tp$statistic),
                                   p = if (is.null(tp)) NA else fmt(tp$p.value)))
  }
  names(rows)[3:4] <- c(a_role, b_role)
  cat("\n##", title, "\n")
  print(rows, row.names = FALSE)
}

# ---- 1. OCIP assistance: paired within participant ----
ocip_assistance <- function() {
  rate <- list(a = numeric(0), b = numeric(0))
  va <- list()
  vb <- list()
  ma <- list()
  mb <- list()
  for (code in names(by_person)) {
    s <- sessions_of(by_person[[code]])
    assisted <- NULL
    unassisted <- NULL
    for (x in s) {
      if (is.null(assisted) && all_assisted(x, "ocip")) assisted <- x
      if (is.null(unassisted) && all_assisted(x, "none")) unassisted <- x
    }
    if (is.null(assisted) || is.null(unassisted)) next
    rate$a <- c(rate$a, mean(unassisted$success))
    rate$b <- c(rate$b, mean(assisted$success))
    k <- seq_len(min(nrow(assisted), nrow(unassisted)))
    for (m in measures) {
      a <- unassisted[[m]][k]
      b <- assisted[[m]][k]
      keep <- !is.na(a) & !is.na(b)
      va[[m]] <- c(va[[m]], a[keep])
      vb[[m]] <- c(vb[[m]], b[keep])
      if (any(keep)) {
        ma[[m]] <- c(ma[[m]], mean(a[keep]))
        mb[[m]] <- c(mb[[m]], mean(b[keep]))
      }
    }
  }
  if (length(rate$a) == 0) {
    cat("\n## OCIP assistance\nNo data.\n")
    return(invisible())
  }
  base <- "/ocip_assistance/rows/"
  emit <- function(ptr, b, a) {
    put_summary(paste0(ptr, "/a"), a)
    put_summary(paste0(ptr, "/b"), b)
    put(paste0(ptr, "/delta"), mean(b) - mean(a))
    tt <- t_or_null(b, a, paired = TRUE)
    put_test(paste0(ptr, "/test"), tt)
    put_d(paste0(ptr, "/effect_size"), b, a, TRUE)
    tt
  }
  rows <- data.frame()
  tt <- emit(paste0(base, 0), rate$b, rate$a)
  rows <- rbind(rows, data.frame(measure = "Success rate", unit = "participants",
                                 t = if (is.null(tt)) NA else fmt(tt$statistic),
                                 p = if (is.null(tt)) NA else fmt(tt$p.value)))
  for (i in seq_along(measures)) {
    m <- measures[i]
    tt <- emit(paste0(base, i), vb[[m]], va[[m]])
    tp <- emit(paste0(base, i, "/participant_means"), mb[[m]], ma[[m]])
    rows <- rbind(rows, data.frame(measure = measure_names[i], unit = "trial pairs",
                                   t = fmt(tt$statistic), p = fmt(tt$p.value)))
    rows <- rbind(rows, data.frame(measure = measure_names[i], unit = "participant means",
                                   t = if (is.null(tp)) NA else fmt(tp$statistic),
                                   p = if (is.null(tp)) NA else fmt(tp$p.value)))
  }
  # the participant-level delta is not in the report; drop what emit() put for it
  drop <- grepl("/participant_means/delta$", out_ptr)
  out_ptr <<- out_ptr[!drop]
  out_val <<- out_val[!drop]
  cat("\n## OCIP study: assisted vs unassisted session (paired t)\n")
  print(rows, row.names = FALSE)
}
ocip_assistance()

# ---- 2. MIG study: sets 1, 2 and 3; blocks of five ----
mig_roles <- sapply(by_person, mig_role)
mig_set <- function(set) function(p) {
  s <- first_session(p)
  s[s$set_number == set, ]
}
drop_participant_delta <- function() {
  drop <- grepl("/participant_means/delta$", out_ptr)
  out_ptr <<- out_ptr[!drop]
  out_val <<- out_val[!drop]
}
for (set in 1:3) {
  two_groups(paste0("mig_set", set), paste("MIG study: set", set, "training vs control (Welch)"),
             mig_roles, "control", "training", mig_set(set), "welch")
}
drop_participant_delta()

mig_members <- names(mig_roles)[!is.na(mig_roles)]
if (any(mig_roles[mig_members] == "training") && any(mig_roles[mig_members] == "control")) {
  for (i in seq_along(measures)) {
    cells <- list()
    for (code in mig_members) {
      s <- first_session(by_person[[code]])
      s <- s[s$set_number %in% c(1, 3) & !is.na(s[[measures[i]]]), ]
      g <- if (mig_roles[[code]] == "training") "training" else "control"
      for (r in seq_len(nrow(s))) {
        key <- sprintf("%09d %09d", s$set_number[r], (s$trial_number[r] - 1) %/% 5 + 1)
        cells[[key]][[g]] <- c(cells[[key]][[g]], s[[measures[i]]][r])
      }
    }
    keys <- sort(names(cells))
    for (j in seq_along(keys)) {
      ptr <- paste0("/mig_blocks/", i - 1, "/rows/", j - 1)
      parts <- as.integer(strsplit(keys[j], " ")[[1]])
      put(paste0(ptr, "/set"), parts[1])
      put(paste0(ptr, "/block"), parts[2])
      put_summary(paste0(ptr, "/training"), cells[[keys[j]]][["training"]])
      put_summary(paste0(ptr, "/control"), cells[[keys[j]]][["control"]])
    }
  }
}

# ---- 3. PRA of MIG vs OCIP ----
pra_values <- list()
for (r in seq_len(nrow(tr))) {
  if (tr$assistance[r] != "none" && !is.na(tr$pra[r])) {
    key <- paste(tr$assistance[r], "applied")
    pra_values[[key]] <- c(pra_values[[key]], tr$pra[r] * 100)
  }
  if (tr$shadow_criterion[r] != "" && !is.na(tr$shadow_pra[r])) {
    key <- paste(tr$shadow_criterion[r], "shadow")
    pra_values[[key]] <- c(pra_values[[key]], tr$shadow_pra[r] * 100)
  }
}
pra_keys <- sort(names(pra_values), method = "radix")
for (j in seq_along(pra_keys)) {
  put_summary(paste0("/pra/rows/", j - 1, "/pra_percent"), pra_values[[pra_keys[j]]])
}
if (!is.null(pra_values[["mig applied"]]) && !is.null(pra_values[["ocip applied"]])) {
  mig <- pra_values[["mig applied"]]
  ocip <- pra_values[["ocip applied"]]
  put_test("/pra/mig_minus_ocip", t_or_null(mig, ocip))
  put_d("/pra/mig_minus_ocip_effect_size", mig, ocip, FALSE)
}

# ---- 4. PRA correlations ----
put_cor <- function(ptr, x, y) {
  put(paste0(ptr, "/n"), length(x))
  if (length(x) < 3 || sd(x) == 0 || sd(y) == 0) return(invisible())
  ct <- cor.test(x, y)
  put(paste0(ptr, "/r"), unname(ct$estimate))
  put(paste0(ptr, "/p"), ct$p.value)
  if (length(x) > 3) {
    put(paste0(ptr, "/ci_low"), ct$conf.int[1])
    put(paste0(ptr, "/ci_high"), ct$conf.int[2])
  }
}
assisted <- tr[tr$assistance != "none" & !is.na(tr$pra), ]
criteria <- sort(unique(assisted$assistance), method = "radix")
skill <- setNames(people$synthetic_skill, people$participant)
for (ci in seq_along(criteria)) {
  a <- assisted[assisted$assistance == criteria[ci], ]
  initial <- t(sapply(a$participant, function(code) {
    p <- by_person[[code]]
    first <- p[p$session == p$session[1] & p$set_number == p$set_number[1], ]
    if (!all_assisted(first, "none")) return(rep(NA, 5))
    c(mean(first$success), sapply(measures, function(m) mean(first[[m]], na.rm = TRUE)))
  }))
  ptr <- paste0("/initial_skill/", ci - 1, "/rows/")
  for (m in 1:5) {
    keep <- is.finite(initial[, m])
    put_cor(paste0(ptr, m - 1), initial[keep, m], a$pra[keep] * 100)
  }
  s <- skill[a$participant]
  keep <- !is.na(s)
  put_cor(paste0(ptr, 5), s[keep], a$pra[keep] * 100)
  for (m in seq_along(measures)) {
    keep <- !is.na(a[[measures[m]]])
    put_cor(paste0("/current_performance/", ci - 1, "/rows/", m - 1), a[[measures[m]]][keep],
            a$pra[keep] * 100)
  }
}

# ---- 6, 7. Retention and the ANOVAs ----
ocip_roles <- sapply(by_person, ocip_role)
second_session <- function(p) sessions_of(p)[[2]]
two_groups("ocip_retention", "OCIP study: second session, trained vs control (Student)",
           ocip_roles, "control", "trained", second_session, "student")
drop_participant_delta()

# The mixed ANOVA of one measure over blocks of five of `sets`, as the report selects them.
block_anova <- function(key, title, roles, trials_of, sets) {
  members <- names(roles)[!is.na(roles)]
  if (length(members) == 0) {
    for (i in seq_along(measures)) {
      put(paste0("/", key, "/", i - 1, "/participants/training"), 0)
      put(paste0("/", key, "/", i - 1, "/participants/control"), 0)
    }
    return(invisible())
  }
  trials <- lapply(members, function(code) trials_of(by_person[[code]]))
  names(trials) <- members
  if (is.null(sets)) sets <- sort(unique(unlist(lapply(trials, function(x) x$set_number))))
  last <- sapply(sets, function(s) {
    max(c(0, unlist(lapply(trials, function(x) x$trial_number[x$set_number == s]))))
  })
  blocks <- last %/% 5
  levels <- unlist(lapply(seq_along(sets), function(i) {
    if (blocks[i] > 0) paste0("s", sets[i], "b", seq_len(blocks[i])) else character(0)
  }))
  for (i in seq_along(measures)) {
    m <- measures[i]
    rows <- list()
    for (code in members) {
      x <- trials[[code]]
      x <- x[!is.na(x[[m]]), ]
      cell <- c()
      for (si in seq_along(sets)) {
        for (b in seq_len(blocks[si])) {
          v <- x[[m]][x$set_number == sets[si] & (x$trial_number - 1) %/% 5 + 1 == b]
          cell <- c(cell, if (length(v) == 5) mean(v) else NA)
        }
      }
      if (all(!is.na(cell))) rows[[code]] <- cell
    }
    kept <- names(rows)
    grp <- roles[kept]
    ptr <- paste0("/", key, "/", i - 1)
    put(paste0(ptr, "/participants/training"), sum(grp %in% c("training", "trained")))
    put(paste0(ptr, "/participants/control"), sum(grp == "control"))
    if (length(levels) < 2 || length(unique(grp)) < 2) next
    y <- do.call(rbind, rows)
    long <- data.frame(participant = factor(rep(kept, times = length(levels))),
                       group = factor(rep(grp, times = length(levels))),
                       block = factor(rep(levels, each = length(kept)), levels = levels),
                       y = as.vector(y))
    fit <- aov(y ~ group * block + Error(participant / block), data = long)
    st <- summary(fit)
    between <- st[["Error: participant"]][[1]]
    within <- st[["Error: participant:block"]][[1]]
    rownames(between) <- trimws(rownames(between))
    rownames(within) <- trimws(rownames(within))
    errors <- between["Residuals", "Sum Sq"] + within["Residuals", "Sum Sq"]
    effect <- function(name, stratum, row) {
      e <- paste0(ptr, "/effects/", name)
      ss <- stratum[row, "Sum Sq"]
      sse <- stratum["Residuals", "Sum Sq"]
      put(paste0(e, "/df1"), stratum[row, "Df"])
      put(paste0(e, "/df2"), stratum["Residuals", "Df"])
      put(paste0(e, "/ss"), ss)
      put(paste0(e, "/mse"), stratum["Residuals", "Mean Sq"])
      put(paste0(e, "/F"), stratum[row, "F value"])
      put(paste0(e, "/p"), stratum[row, "Pr(>F)"])
      put(paste0(e, "/partial_eta2"), ss / (ss + sse))
      put(paste0(e, "/cohens_f"), sqrt(ss / sse))
      put(paste0(e, "/generalized_eta2"), ss / (ss + errors))
      c(F = stratum[row, "F value"], p = stratum[row, "Pr(>F)"])
    }
    fg <- effect("group", between, "group")
    fb <- effect("block", within, "block")
    fi <- effect("group_x_block", within, "group:block")
    # Sphericity: the multivariate linear model of the blocks on the group.
    g <- factor(grp)
    mlm <- lm(y ~ g)
    idata <- data.frame(block = factor(levels, levels = levels))
    sph <- stats:::sphericity(SSD(mlm), X = ~1, idata = idata)
    put(paste0(ptr, "/sphericity/gg_epsilon"), sph$GG.eps)
    put(paste0(ptr, "/sphericity/hf_epsilon"), sph$HF.eps)
    pp <- length(levels) - 1
    put(paste0(ptr, "/sphericity/df"), pp * (pp + 1) / 2 - 1)
    n <- SSD(mlm)$df
    mt <- if (n >= pp) mauchly.test(mlm, X = ~1, idata = idata) else NULL
    if (!is.null(mt)) {
      w <- unname(mt$statistic)
      put(paste0(ptr, "/sphericity/W"), w)
      put(paste0(ptr, "/sphericity/p"), mt$p.value)
      # the chi-squared of Mauchly's p, -n rho log W (mauchly.test.SSD's z)
      rho <- 1 - (2 * pp^2 + pp + 2) / (6 * pp * n)
      put(paste0(ptr, "/sphericity/chi2"), -n * rho * log(w))
    }
    sp <- anova(mlm, X = ~1, idata = idata, test = "Spherical")
    put(paste0(ptr, "/effects/block/p_gg"), sp["(Intercept)", "G-G Pr"])
    put(paste0(ptr, "/effects/block/p_hf"), sp["(Intercept)", "H-F Pr"])
    put(paste0(ptr, "/effects/group_x_block/p_gg"), sp["g", "G-G Pr"])
    put(paste0(ptr, "/effects/group_x_block/p_hf"), sp["g", "H-F Pr"])
    cat("\n##", title, "-", measure_names[i], "(", length(kept), "participants,",
        length(levels), "blocks )\n")
    print(st)
    cat("Mauchly W =", if (is.null(mt)) NA else fmt(mt$statistic), " p =",
        if (is.null(mt)) NA else fmt(mt$p.value), "; GG eps =", fmt(sph$GG.eps), " HF eps =",
        fmt(sph$HF.eps), "\n")
    print(sp)
  }
}
block_anova("mig_anova", "MIG study: group x block, sets 1 and 3", mig_roles, first_session,
            c(1, 3))
block_anova("ocip_anova", "OCIP study: group x block, second session", ocip_roles,
            second_session, NULL)

if (!is.null(values_path)) {
  write.csv(data.frame(pointer = out_ptr, value = sprintf("%.17g", out_val)), values_path,
            row.names = FALSE, quote = TRUE)
  cat("\nWrote", length(out_ptr), "values to", values_path, "\n")
}
