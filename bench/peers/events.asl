// W3: each belief event +e(N) is handled by a plan that retracts the belief.
// The harness adds the beliefs e(0), e(1), ... from Python: one at a time
// (running the agent after each), or all first and then runs the agent.
+e(N) <- -e(N).
