package origharness;

import java.awt.Color;
import java.lang.reflect.Field;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.Random;

import org.jbox2d.common.Vec2;
import org.jbox2d.dynamics.Body;
import org.jbox2d.dynamics.World;

import sim.util.Double2D;
import za.redbridge.simulator.config.SimConfig;
import za.redbridge.simulator.khepera.UltrasonicSensor;
import za.redbridge.simulator.object.PhysicalObject;
import za.redbridge.simulator.object.RobotObject;
import za.redbridge.simulator.object.WallObject;
import za.redbridge.simulator.phenotype.Phenotype;
import za.redbridge.simulator.physics.SimulationContactListener;
import za.redbridge.simulator.sensor.AgentSensor;
import za.redbridge.simulator.sensor.sensedobjects.SensedObject;

/**
 * The original's ultrasonic readings of the arena's walls, in its own objects: a fresh JBox2D world per
 * case with the four walls as Simulation.createWalls makes them (a 20 x 20 arena; named here west x = 0,
 * east x = 20, south y = 0, north y = 20) and one robot (radius 0.15, mass 0.7) carrying the Khepera
 * morphology's three UltrasonicSensors (bearings 0, (float) PI / 2, (float) -PI / 2, orientation 0; range 4,
 * field of view 1.22). The robot is created at the case's pose, the world stepped twice (0.1 s, 6, 3) with
 * the robot at rest so that its sensor fixtures' contacts begin, and each sensor's sense() read, as
 * RobotObject.step does.
 *
 * Cases: "along": the robot at lateral distance L from each wall (L = 0.2, 0.5, 1, 2, 2.3, 2.32, 3 m at the
 * middle of its side; L = 0.5 m 1 m short of its high corner, 1.5 m 3 m short of its low one), heading on an
 * axis plus an offset (0, +-1e-6, +-5e-5, +-6e-5, +-1e-4, +-5e-4, +-1e-3 rad), so that one of its fields runs along the wall (the others square to it or away);
 * "control": random poses (java.util.Random(SEED)) with headings at least 0.05 rad from any axis.
 *
 * Prints per case: set, x, y, angle (the body's, floats), the body's Rot c and s, then per sensor the
 * reading (a double), the nearest sensed object's distance (float, or nan) and which object (a wall's
 * name, or "-"), then "moved" if the body's pose changed in the two steps (a case to discard).
 * usage: UltrasonicWalls SEED CONTROLS
 */
public class UltrasonicWalls {
    static final float R = 0.15f, MASS = 0.7f;
    static final String[] WALLS = {"west", "east", "south", "north"};

    static class Fixed implements Phenotype {
        final List<AgentSensor> sensors = new ArrayList<>(Arrays.<AgentSensor>asList(
                new UltrasonicSensor(0f, 0f), new UltrasonicSensor((float) Math.PI / 2, 0f),
                new UltrasonicSensor((float) -Math.PI / 2, 0f)));

        @Override public List<AgentSensor> getSensors() { return sensors; }
        @Override public Double2D step(List<List<Double>> list) { return new Double2D(0, 0); }
        @Override public Phenotype clone() { return new Fixed(); }
        @Override public void configure(Map<String, Object> m) {}
    }

    static final Field SENSED;
    static {
        try {
            SENSED = AgentSensor.class.getDeclaredField("sensedObjects");
            SENSED.setAccessible(true);
        } catch (NoSuchFieldException e) {
            throw new IllegalStateException(e);
        }
    }

    static void measure(String set, float x, float y, float angle) throws Exception {
        World world = new World(new Vec2());
        world.setContactListener(new SimulationContactListener());
        // Simulation.createWalls: left (x = 0), right (x = w), top (y = 0), bottom (y = h)
        PhysicalObject[] walls = new PhysicalObject[4];
        Double2D v1 = new Double2D(0, -10), v2 = new Double2D(0, 10);
        walls[0] = new WallObject(world, new Double2D(0, 10), v1, v2);
        walls[1] = new WallObject(world, new Double2D(20, 10), v1, v2);
        v1 = new Double2D(-10, 0);
        v2 = new Double2D(10, 0);
        walls[2] = new WallObject(world, new Double2D(10, 0), v1, v2);
        walls[3] = new WallObject(world, new Double2D(10, 20), v1, v2);
        Fixed phenotype = new Fixed();
        RobotObject robot = new RobotObject(world, new Vec2(x, y), angle, R, MASS, Color.BLACK, phenotype,
                SimConfig.Direction.SOUTH);
        Body body = robot.getBody();
        world.step(0.1f, 6, 3);
        world.step(0.1f, 6, 3);
        boolean moved = body.getPosition().x != x || body.getPosition().y != y || body.getAngle() != angle;
        StringBuilder line = new StringBuilder(String.format("%s %.9g %.9g %.9g %.9g %.9g", set, x, y, angle,
                body.getTransform().q.c, body.getTransform().q.s));
        for (AgentSensor sensor : phenotype.sensors) {
            List<Double> reading = sensor.sense();
            @SuppressWarnings("unchecked")
            List<SensedObject> sensed = (List<SensedObject>) SENSED.get(sensor);
            String name = "-";
            float d = Float.NaN;
            if (!sensed.isEmpty()) {
                d = sensed.get(0).getDistance();
                for (int k = 0; k < 4; k++) if (sensed.get(0).getObject() == walls[k]) name = WALLS[k];
                if (name.equals("-")) name = "other";
            }
            line.append(String.format(" %.17g %.9g %s", reading.get(0), d, name));
        }
        if (moved) line.append(" moved");
        System.out.println(line);
    }

    public static void main(String[] args) throws Exception {
        Locale.setDefault(Locale.ROOT);
        long seed = Long.parseLong(args[0]);
        int controls = Integer.parseInt(args[1]);
        double[] offsets = {0, 1e-6, -1e-6, 5e-5, -5e-5, 6e-5, -6e-5, 1e-4, -1e-4, 5e-4, -5e-4, 1e-3, -1e-3};
        double[] axes = {0, Math.PI / 2, Math.PI, -Math.PI / 2};
        double[] lateral = {0.2, 0.5, 1.0, 2.0, 2.3, 2.32, 3.0};
        for (int k = 0; k < 4; k++) {
            // (lateral, along): lateral from wall k inward, along its side from its low end
            List<double[]> spots = new ArrayList<>();
            for (double l : lateral) spots.add(new double[]{l, 10});
            spots.add(new double[]{0.5, 19});
            spots.add(new double[]{1.5, 3});
            for (double[] spot : spots) {
                double l = spot[0], a = spot[1];
                double x = k == 0 ? l : k == 1 ? 20 - l : a;
                double y = k == 2 ? l : k == 3 ? 20 - l : a;
                for (double axis : axes) {
                    for (double off : offsets) measure("along", (float) x, (float) y, (float) (axis + off));
                }
            }
        }
        Random random = new Random(seed);
        int n = 0;
        while (n < controls) {
            double x = 0.2 + random.nextDouble() * 19.6, y = 0.2 + random.nextDouble() * 19.6;
            double angle = (random.nextDouble() * 2 - 1) * Math.PI;
            double quarter = Math.PI / 2;
            double off = Math.abs(angle / quarter - Math.rint(angle / quarter)) * quarter;
            if (off < 0.05) continue;
            measure("control", (float) x, (float) y, (float) angle);
            n++;
        }
    }
}
