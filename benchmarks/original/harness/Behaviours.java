package origharness;

import java.awt.Color;
import java.util.ArrayList;
import java.util.Collections;
import java.util.IdentityHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.Random;

import org.jbox2d.common.Vec2;

import sim.util.Double2D;
import za.redbridge.simulator.PlacementArea;
import za.redbridge.simulator.Simulation;
import za.redbridge.simulator.config.SimConfig;
import za.redbridge.simulator.factories.HomogeneousRobotFactory;
import za.redbridge.simulator.object.ResourceObject;
import za.redbridge.simulator.object.RobotObject;
import za.redbridge.simulator.phenotype.Phenotype;
import za.redbridge.simulator.sensor.AgentSensor;

/**
 * Behaviours of the original beyond Calib's table, in its own objects and MASON's shuffled schedule
 * (Calib.Scene; seeds 1..SEEDS), as neatm.sim.calibration measures them in world=original:
 *
 * - carrier: a robot welded (at its weld pose) to a small resource at (10, 12), facing east / west /
 *   north, or facing east with the resource against the east wall; the pickup heuristic steers it; the
 *   step at which the resource is collected (0: not within 3,000 steps);
 * - wall: a robot at (10, 19.5) driving (1, 1) toward the north wall 11 degrees off square; after 500
 *   steps its heading's distance from square (rad) and how far it moved over steps 100-500 (m);
 * - approach: n robots abreast, 0.5 m south of a resource at (10, 12), driving (1, 1) north with the
 *   pickup on; after 100 steps the robots bound and the resource's displacement (m);
 * - episode: the exp2 / exp3 layout (the yml configs, 20 robots, layout seed = the episode's seed) with a
 *   wandering controller (each robot's wheels redrawn uniformly in [-1, 1] every 20 steps from its own
 *   java.util.Random(seed * 1000 + robot)) for 10,000 steps or until all are collected: pickups (robots
 *   becoming bound), resources collected, value collected, cooperative collections (2+ robots joined
 *   the step before) and the team fitness.
 *
 * usage: Behaviours SEEDS CONFIG_DIR   prints one line per measurement and seed
 */
public class Behaviours {

    static int carrier(String facing, long seed) {
        boolean wall = facing.equals("east-wall");
        double heading = facing.startsWith("east") ? 0 : facing.equals("west") ? Math.PI : Math.PI / 2;
        double bx = wall ? 20 - 0.2 - 0.001 : 10, by = 12;
        double off = 0.2 + Calib.R + 0.01;
        Calib.Scene s = new Calib.Scene()
                .robot(Calib.pose(bx - off * Math.cos(heading), by - off * Math.sin(heading), heading), 1, 1)
                .resource(0, Calib.pose(bx, by, 0)).start(seed);
        ResourceObject res = s.resources.get(0);
        if (!res.tryPickup(s.robots.get(0))) throw new IllegalStateException("pickup refused");
        for (int t = 1; t <= 3000; t++) {
            s.step(1);
            if (res.isCollected()) return t;
        }
        return 0;
    }

    static double[] wall(long seed) {
        double heading = Math.PI / 2 - Math.toRadians(11);
        Calib.Scene s = new Calib.Scene().robot(Calib.pose(10, 19.5, heading), 1, 1)
                .resource(0, Calib.FAR).start(seed);
        RobotObject r = s.robots.get(0);
        s.step(100);
        Vec2 p = r.getBody().getPosition().clone();
        s.step(400);
        double a = r.getBody().getAngle() - Math.PI / 2;
        a = Math.atan2(Math.sin(a), Math.cos(a));
        return new double[]{Math.abs(a), Calib.dist(r.getBody().getPosition(), p)};
    }

    static double[] approach(int size, int n, long seed) {
        float half = Calib.SIDE[size] / 2;
        Calib.Scene s = new Calib.Scene();
        for (int i = 0; i < n; i++) {
            s.robot(Calib.pose(10 + (i - (n - 1) / 2.0) * 0.302, 12 - half - 0.152 - 0.5, Math.PI / 2), 1, 1);
        }
        s.resource(size, Calib.pose(10, 12, 0)).start(seed);
        s.step(100);
        int bound = 0;
        for (RobotObject r : s.robots) bound += r.isBoundToResource() ? 1 : 0;
        return new double[]{bound, Calib.dist(s.resources.get(0).getBody().getPosition(), new Vec2(10, 12))};
    }

    /** Wheels redrawn every 20 of its own steps from its own seeded stream. */
    static class Wander implements Phenotype {
        final long seed;
        int clones = 0, steps = 0;
        Random random;
        double left, right;

        Wander(long seed) { this.seed = seed; }

        @Override public List<AgentSensor> getSensors() { return Collections.emptyList(); }

        @Override public Double2D step(List<List<Double>> list) {
            if (steps++ % 20 == 0) {
                left = 2 * random.nextDouble() - 1;
                right = 2 * random.nextDouble() - 1;
            }
            return new Double2D(left, right);
        }

        @Override public Phenotype clone() {
            Wander w = new Wander(seed);
            w.random = new Random(seed * 1000 + clones++);
            return w;
        }

        @Override public void configure(Map<String, Object> m) {}
    }

    static double[] episode(String yml, long seed) {
        SimConfig config = new SimConfig(yml);
        config.setSimulationSeed(seed);
        HomogeneousRobotFactory rf = new HomogeneousRobotFactory(new Wander(seed), config.getRobotMass(),
                config.getRobotRadius(), Color.BLACK, config.getObjectsRobots());
        Simulation sim = new Simulation(config, rf);
        sim.start();
        Object area = Calib.field(sim, Simulation.class, "placementArea");
        Map<?, ?> placements = (Map<?, ?>) Calib.field(area, PlacementArea.class, "placements");
        List<RobotObject> robots = new ArrayList<>();
        List<ResourceObject> resources = new ArrayList<>();
        for (Object o : placements.keySet()) {
            if (o instanceof RobotObject) robots.add((RobotObject) o);
            if (o instanceof ResourceObject) resources.add((ResourceObject) o);
        }
        Map<RobotObject, Boolean> bound = new IdentityHashMap<>();
        Map<ResourceObject, Integer> holders = new IdentityHashMap<>();
        Map<ResourceObject, Boolean> collected = new IdentityHashMap<>();
        for (RobotObject r : robots) bound.put(r, false);
        for (ResourceObject r : resources) { holders.put(r, 0); collected.put(r, false); }
        int pickups = 0, cooperative = 0, steps = 0;
        for (int t = 0; t < config.getSimulationIterations(); t++) {
            sim.schedule.step(sim);
            steps++;
            for (RobotObject r : robots) {
                boolean b = r.isBoundToResource();
                if (b && !bound.get(r)) pickups++;
                bound.put(r, b);
            }
            int done = 0;
            for (ResourceObject r : resources) {
                boolean c = r.isCollected();
                if (c && !collected.get(r) && holders.get(r) >= 2) cooperative++;
                collected.put(r, c);
                holders.put(r, r.getNumberPushingRobots());
                done += c ? 1 : 0;
            }
            if (done == resources.size()) break;
        }
        int n = 0;
        double value = 0;
        for (ResourceObject r : resources) if (r.isCollected()) { n++; value += r.getValue(); }
        double total = config.getResourceFactory().getTotalResourceValue();
        return new double[]{pickups, n, value, cooperative, steps, sim.getFitness().getTeamFitness(), total};
    }

    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        int seeds = Integer.parseInt(args[0]);
        String dir = args[1];
        for (String facing : new String[]{"east", "west", "north", "east-wall"}) {
            for (int sd = 1; sd <= seeds; sd++) {
                System.out.printf("carrier %s seed %d delivered_at %d%n", facing, sd, carrier(facing, sd));
            }
        }
        for (int sd = 1; sd <= seeds; sd++) {
            double[] w = wall(sd);
            System.out.printf("wall seed %d off_square %.4f moved %.4f%n", sd, w[0], w[1]);
        }
        for (int size = 1; size < 3; size++) {
            for (int n = 2; n <= 3; n++) {
                for (int sd = 1; sd <= seeds; sd++) {
                    double[] a = approach(size, n, sd);
                    System.out.printf("approach %s %d seed %d bound %d moved %.4f%n", Calib.SIZE_NAME[size], n, sd,
                            (int) a[0], a[1]);
                }
            }
        }
        for (String exp : new String[]{"medium", "large"}) {
            for (int sd = 1; sd <= seeds; sd++) {
                double[] e = episode(dir + "/" + exp + "SimConfig.yml", sd);
                System.out.printf("episode %s seed %d pickups %d collected %d value %.1f cooperative %d steps %d"
                        + " team_fitness %.4f value_total %.1f%n", exp.equals("medium") ? "exp2" : "exp3", sd,
                        (int) e[0], (int) e[1], e[2], (int) e[3], (int) e[4], e[5], e[6]);
            }
        }
    }
}
